/* Road profiles (jounce/road.h): the spec parser of --road, the profile kinds and their
 * heights and slopes, the ISO 8608 synthesis, the file reader, and the wheel's view of it all
 * (r(t), r'(t) and the stop times at a speed and an axle offset). The random road is a sum of
 * cosines at the harmonics n_k = k / L of its length L with amplitudes sqrt(2 Gd(n_k) / L)
 * (the variance of each band is then exactly Gd dn) and seeded random phases, summed by an
 * inverse FFT onto a grid fine enough for cubic Hermite interpolation between the points
 * (height and exact slope at each): evaluating 20 000 cosines per right-hand side would cost
 * more than the whole vehicle. The grid is C1, so its points are not stop times. */
#include "jounce/road.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fft.h"
#include "core/readfile.h"
#include "jounce/limits.h"
#include "jounce/model.h"

/* The band of the random road, cycles/m: wavelengths of 100 m down to 0.1 m, wider than ISO
 * 8608's classification band (0.011 .. 2.83) on both sides; shorter waves are swallowed by
 * the tyre's contact patch, longer ones are hills. */
#define ISO_N_MIN 0.01
#define ISO_N_MAX 10.0
/* Grid points per shortest wavelength: cubic Hermite's relative error there is
 * (2 pi / 8)^4 / 384 = 1e-3, on a component whose amplitude is the smallest of the band. */
#define ISO_POINTS_PER_WAVE 8.0

enum { K_STEP, K_RAMP, K_HALF_SINE, K_POTHOLE, K_SINE, K_CHIRP, K_ISO, K_FILE };

typedef struct {
  int kind;
  unsigned tracks; /* bit JN_TRACK_LEFT, bit JN_TRACK_RIGHT */
  int in_time;     /* a profile of t, not of s */
  int delay;       /* a profile in time delayed by offset / speed */
  double h, len, at, amp, wl, freq, f0, f1, dur;
  long n;       /* iso8608: grid points (a power of two); file: knots */
  double ds;    /* iso8608: grid spacing */
  double *s;    /* file: the knots */
  double *v[2]; /* per track: heights at the grid points or knots */
  double *d[2]; /* iso8608, per track: slopes dr/ds at the grid points */
} profile;

struct jn_road {
  jn_ctx *ctx;
  int n, cap;
  profile *p;
  double speed, s0;
};

/* ---- units ---- */

/* A speed: a velocity (m/s, or jounce's other velocity suffixes), or km/h written "kmh" or
 * "km/h", the unit a road speed is usually given in. */
int jn_parse_speed(const char *s, double *out) {
  static const char *const kmh[] = {"km/h", "kmh"};
  size_t len = strlen(s);
  for (int u = 0; u < 2; u++) {
    size_t ls = strlen(kmh[u]);
    if (len > ls && strcmp(s + len - ls, kmh[u]) == 0) {
      char buf[64];
      if (len - ls >= sizeof buf) return JN_ERR_INPUT;
      memcpy(buf, s, len - ls);
      buf[len - ls] = '\0';
      if (jn_parse_number(buf, out) != JN_OK) return JN_ERR_INPUT;
      *out /= 3.6;
      return JN_OK;
    }
  }
  return jn_parse_quantity_as(s, JN_UNIT_VELOCITY, out);
}

/* ---- the spec: KIND:KEY=VALUE,... ---- */

#define SPEC_MAX_KEYS 16

typedef struct {
  jn_ctx *ctx;
  const char *kind;
  const char *allowed; /* "height,length,at,track" */
  int n;
  char *key[SPEC_MAX_KEYS], *val[SPEC_MAX_KEYS];
} spec;

static char *trim(char *s) {
  while (isspace((unsigned char)*s))
    s++;
  size_t n = strlen(s);
  while (n > 0 && isspace((unsigned char)s[n - 1]))
    s[--n] = '\0';
  return s;
}

static int key_allowed(const char *allowed, const char *key) {
  size_t lk = strlen(key);
  for (const char *p = allowed; *p;) {
    const char *e = strchr(p, ',');
    size_t l = e ? (size_t)(e - p) : strlen(p);
    if (l == lk && strncmp(p, key, l) == 0) return 1;
    p += l + (e ? 1 : 0);
  }
  return 0;
}

/* Splits `rest` (modified in place) into keys and values and checks them against the kind. */
static int spec_split(spec *ps, char *rest) {
  ps->n = 0;
  for (char *item = rest; item;) {
    char *next = strchr(item, ',');
    if (next) *next++ = '\0';
    char *eq = strchr(item, '=');
    char *key = trim(item);
    if (!eq) {
      if (*key == '\0' && !next && ps->n == 0) break; /* "step:" with no keys at all */
      return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': '%s' is not KEY=VALUE (keys: %s)", ps->kind,
                     key, ps->allowed);
    }
    *eq = '\0';
    key = trim(item);
    char *val = trim(eq + 1);
    if (!key_allowed(ps->allowed, key))
      return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': unknown key '%s' (keys: %s)", ps->kind, key,
                     ps->allowed);
    if (*val == '\0')
      return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': %s= has no value", ps->kind, key);
    for (int i = 0; i < ps->n; i++)
      if (strcmp(ps->key[i], key) == 0)
        return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': %s= is given twice", ps->kind, key);
    if (ps->n == SPEC_MAX_KEYS)
      return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': more than %d keys", ps->kind,
                     SPEC_MAX_KEYS);
    ps->key[ps->n] = key;
    ps->val[ps->n++] = val;
    item = next;
  }
  return JN_OK;
}

static const char *spec_get(const spec *ps, const char *key) {
  for (int i = 0; i < ps->n; i++)
    if (strcmp(ps->key[i], key) == 0) return ps->val[i];
  return NULL;
}

enum { Q_ANY, Q_POSITIVE, Q_NONNEG };

/* A quantity in `unit` (jounce/model.h: a bare number is SI); `need` says whether it may be
 * missing (then *out keeps its value). */
static int spec_quantity(const spec *ps, const char *key, jn_unit unit, int sign, int need,
                         double *out) {
  const char *v = spec_get(ps, key);
  double x;
  if (!v) {
    if (need) return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': %s= is missing", ps->kind, key);
    return JN_OK;
  }
  if (jn_parse_quantity_as(v, unit, &x) != JN_OK) {
    if (unit == JN_UNIT_NONE)
      return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': %s=%s: not a number", ps->kind, key, v);
    return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': %s=%s: not a length (%s)", ps->kind, key, v,
                   jn_unit_suffixes(unit));
  }
  if ((sign == Q_POSITIVE && !(x > 0)) || (sign == Q_NONNEG && x < 0))
    return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': %s=%s: must be %s", ps->kind, key, v,
                   sign == Q_POSITIVE ? "positive" : "zero or more");
  *out = x;
  return JN_OK;
}

static int spec_length(const spec *ps, const char *key, int sign, int need, double *out) {
  return spec_quantity(ps, key, JN_UNIT_LENGTH, sign, need, out);
}

/* A frequency in Hz, a duration in s: plain numbers. */
static int spec_number(const spec *ps, const char *key, int sign, double *out) {
  return spec_quantity(ps, key, JN_UNIT_NONE, sign, 1, out);
}

/* One of the words in `words` ("left,right,both"); *out is its index. */
static int spec_word(const spec *ps, const char *key, const char *words, int *out) {
  const char *v = spec_get(ps, key);
  if (!v) return JN_OK;
  int i = 0;
  for (const char *p = words; *p; i++) {
    const char *e = strchr(p, ',');
    size_t l = e ? (size_t)(e - p) : strlen(p);
    if (strlen(v) == l && strncmp(p, v, l) == 0) {
      *out = i;
      return JN_OK;
    }
    p += l + (e ? 1 : 0);
  }
  return jn_fail(ps->ctx, JN_ERR_INPUT, "road '%s': %s=%s: not one of %s", ps->kind, key, v, words);
}

/* ---- ISO 8608 ---- */

static uint64_t splitmix64(uint64_t *state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/* A phase uniform in [0, 2 pi) from 53 random bits. */
static double phase(uint64_t *state) {
  return 2.0 * JN_PI * (double)(splitmix64(state) >> 11) * 0x1.0p-53;
}

/* Heights and slopes on the grid from the one-sided spectrum z (length n, z[k] the complex
 * amplitude of harmonic k): r_j = Re sum_k z_k exp(2 pi i k j / n), and the same with
 * i 2 pi n_k z_k for the slope. */
static void iso_grid(double complex *z, double complex *work, long n, double L, double *r,
                     double *d) {
  for (long k = 0; k < n; k++)
    work[k] = z[k] * (I * 2.0 * JN_PI * (double)k / L);
  jn_fft(work, (size_t)n, +1);
  for (long j = 0; j < n; j++)
    d[j] = creal(work[j]);
  memcpy(work, z, (size_t)n * sizeof *work);
  jn_fft(work, (size_t)n, +1);
  for (long j = 0; j < n; j++)
    r[j] = creal(work[j]);
}

static int iso_build(jn_ctx *ctx, profile *p, double gd0, uint64_t seed, double coherence) {
  double L = p->len, need = ceil(L * ISO_N_MAX * ISO_POINTS_PER_WAVE);
  if (!(need <= (double)JN_ROAD_MAX_GRID))
    return jn_fail(ctx, JN_ERR_INPUT, "road 'iso8608': length=%g m: at most %g m", L,
                   JN_ROAD_MAX_GRID / (ISO_N_MAX * ISO_POINTS_PER_WAVE));
  long n = (long)jn_fft_size((size_t)(need < 16 ? 16 : need));
  int status = JN_OK;
  double complex *zl = jn_calloc(ctx, (size_t)n, sizeof *zl);
  double complex *zr = jn_calloc(ctx, (size_t)n, sizeof *zr);
  double complex *work = jn_calloc(ctx, (size_t)n, sizeof *work);
  for (int t = 0; t < 2; t++) {
    if (!(p->tracks & (1u << t))) continue;
    p->v[t] = jn_calloc(ctx, (size_t)n, sizeof *p->v[t]);
    p->d[t] = jn_calloc(ctx, (size_t)n, sizeof *p->d[t]);
    if (!p->v[t] || !p->d[t]) status = JN_ERR_NOMEM;
  }
  if (!zl || !zr || !work || status != JN_OK) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  p->n = n;
  p->ds = L / (double)n;
  /* The right track's phase is the left's plus a shift uniform in [-w, w], w chosen so that
   * E[cos shift] = sin(w) / w = coherence: both tracks keep the exact amplitude of every
   * harmonic (the ISO PSD), and their correlation in every band is the coherence (w = pi at
   * coherence 0: independent phases). */
  uint64_t s1 = seed, s2 = seed ^ 0x5851f42d4c957f2dULL;
  double lo = 0.0, hi = JN_PI;
  for (int it = 0; it < 200 && coherence < 1.0; it++) {
    double w = 0.5 * (lo + hi);
    if (sin(w) / w > coherence)
      lo = w;
    else
      hi = w;
  }
  double width = coherence < 1.0 ? 0.5 * (lo + hi) : 0.0;
  for (long k = 1; k < n / 2; k++) {
    double nk = (double)k / L, a = 0.0;
    double p1 = phase(&s1), p2 = p1 + width * (phase(&s2) / JN_PI - 1.0); /* drawn for every k */
    if (nk >= ISO_N_MIN && nk <= ISO_N_MAX) a = sqrt(2.0 * gd0 * pow(nk / 0.1, -2.0) / L);
    zl[k] = a * (cos(p1) + I * sin(p1));
    zr[k] = a * (cos(p2) + I * sin(p2));
  }
  if (p->tracks & 1u) iso_grid(zl, work, n, L, p->v[0], p->d[0]);
  if (p->tracks & 2u) iso_grid(p->tracks == 3u ? zr : zl, work, n, L, p->v[1], p->d[1]);
cleanup:
  jn_dealloc(ctx, zl);
  jn_dealloc(ctx, zr);
  jn_dealloc(ctx, work);
  return status;
}

/* Cubic Hermite on the periodic grid: height and slope at distance s. */
static void iso_eval(const profile *p, int t, double s, double *r, double *drds) {
  double u = s / p->ds, fl = floor(u), th = u - fl;
  long j;
  if (fabs(fl) < 4e18) { /* n is a power of two: the index modulo n of the integer fl, exactly */
    j = (long)((long long)fl & (long long)(p->n - 1));
  } else {
    double jm = fmod(fl, (double)p->n);
    j = (long)(jm < 0 ? jm + (double)p->n : jm);
  }
  long j1 = j + 1 == p->n ? 0 : j + 1;
  const double *v = p->v[t], *d = p->d[t];
  double h = p->ds, t2 = th * th, t3 = t2 * th;
  *r = (2 * t3 - 3 * t2 + 1) * v[j] + (t3 - 2 * t2 + th) * h * d[j] + (-2 * t3 + 3 * t2) * v[j1] +
       (t3 - t2) * h * d[j1];
  *drds = ((6 * t2 - 6 * th) * (v[j] - v[j1])) / h + (3 * t2 - 4 * th + 1) * d[j] +
          (3 * t2 - 2 * th) * d[j1];
}

/* ---- file profiles ---- */

static int file_fail(jn_ctx *ctx, const char *path, long line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static int file_fail(jn_ctx *ctx, const char *path, long line, const char *fmt, ...) {
  char what[256];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  if (line > 0)
    return jn_fail(ctx, JN_ERR_INPUT, "road 'file': path=%s: line %ld: %s", path, line, what);
  return jn_fail(ctx, JN_ERR_INPUT, "road 'file': path=%s: %s", path, what);
}

/* Splits a CSV line into at most 3 trimmed fields; returns their number (4 = too many). */
static int csv_fields(char *line, char **f) {
  int n = 0;
  for (char *p = line; p;) {
    char *c = strchr(p, ',');
    if (c) *c++ = '\0';
    if (n == 3) return 4;
    f[n++] = trim(p);
    p = c;
  }
  return n;
}

static int file_parse(jn_ctx *ctx, profile *p, const char *path, char *text) {
  long cap = 0, line = 0;
  int ncol = 0, status = JN_OK;
  for (char *ln = text, *next; ln; ln = next) {
    next = strchr(ln, '\n');
    if (next) *next++ = '\0';
    line++;
    char *t = trim(ln), *f[3];
    if (*t == '\0' || *t == '#') continue;
    int nf = csv_fields(t, f);
    if (ncol == 0 && p->n == 0 && isalpha((unsigned char)*f[0])) { /* the header */
      int two = nf == 2 && !strcmp(f[0], "s") && !strcmp(f[1], "height");
      int three = nf == 3 && !strcmp(f[0], "s") && !strcmp(f[1], "left") && !strcmp(f[2], "right");
      if (!two && !three)
        return file_fail(ctx, path, line, "the header must be s,height or s,left,right");
      ncol = nf;
      continue;
    }
    if (ncol == 0) ncol = nf;
    if (nf != ncol || (ncol != 2 && ncol != 3))
      return file_fail(ctx, path, line, "%s columns, expected %s",
                       nf == 4   ? "more than 3"
                       : nf == 1 ? "1"
                       : nf == 2 ? "2"
                                 : "3",
                       ncol == 3 ? "3 (s,left,right)" : "2 (s,height)");
    if (p->n == cap) {
      long nc = cap ? 2 * cap : 256;
      double *s = jn_realloc(ctx, p->s, (size_t)nc * sizeof *s);
      if (s) p->s = s;
      double *l = s ? jn_realloc(ctx, p->v[0], (size_t)nc * sizeof *l) : NULL;
      if (l) p->v[0] = l;
      double *r = l ? jn_realloc(ctx, p->v[1], (size_t)nc * sizeof *r) : NULL;
      if (!r) return JN_ERR_NOMEM;
      p->v[1] = r;
      cap = nc;
    }
    double x[3];
    for (int c = 0; c < ncol; c++)
      if (jn_parse_number(f[c], &x[c]) != JN_OK)
        return file_fail(ctx, path, line, "'%s' is not a finite number", f[c]);
    if (p->n > 0 && !(x[0] > p->s[p->n - 1])) {
      char prev[32];
      snprintf(prev, sizeof prev, "%.17g", p->s[p->n - 1]);
      return file_fail(ctx, path, line, "s = %s does not increase (after %s)", f[0], prev);
    }
    p->s[p->n] = x[0];
    p->v[0][p->n] = x[1];
    p->v[1][p->n] = ncol == 3 ? x[2] : x[1];
    p->n++;
  }
  if (p->n == 0) return file_fail(ctx, path, 0, "no data rows (the file is empty)");
  if (ncol == 3 && p->tracks != 3u)
    return file_fail(ctx, path, 0, "has left and right columns: track= does not apply");
  return status;
}

static int file_load(jn_ctx *ctx, profile *p, const char *path) {
  char *text = NULL;
  size_t size;
  int status = jn_read_file(ctx, path, JN_ROAD_FILE_MAX_BYTES, "a road file", &text, &size);
  if (status == JN_ERR_INPUT) { /* name the key: "road 'file': path=F: is a directory; ..." */
    char msg[512];
    snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(ctx));
    return jn_fail(ctx, JN_ERR_INPUT, "road 'file': path=%s", msg);
  }
  if (status == JN_OK && strlen(text) != size)
    status = file_fail(ctx, path, 0, "contains a NUL byte");
  if (status == JN_OK) status = file_parse(ctx, p, path, text);
  jn_dealloc(ctx, text);
  return status;
}

static void file_eval(const profile *p, int t, double s, double *r, double *drds) {
  const double *k = p->s, *v = p->v[t];
  long n = p->n;
  *drds = 0.0;
  if (s < k[0]) {
    *r = v[0];
    return;
  }
  if (s >= k[n - 1]) {
    *r = v[n - 1];
    return;
  }
  long lo = 0, hi = n - 1; /* k[lo] <= s < k[hi] */
  while (hi - lo > 1) {
    long mid = lo + (hi - lo) / 2;
    if (k[mid] <= s)
      lo = mid;
    else
      hi = mid;
  }
  *drds = (v[hi] - v[lo]) / (k[hi] - k[lo]);
  *r = v[lo] + *drds * (s - k[lo]);
}

/* ---- the kinds ---- */

static const struct {
  const char *name, *keys;
} kinds[] = {
    [K_STEP] = {"step", "height,at,track"},
    [K_RAMP] = {"ramp", "height,length,at,track"},
    [K_HALF_SINE] = {"half-sine", "height,length,at,track"},
    [K_POTHOLE] = {"pothole", "depth,length,at,track"},
    [K_SINE] = {"sine", "amplitude,wavelength,frequency,delay,track"},
    [K_CHIRP] = {"chirp", "amplitude,f0,f1,duration,delay,track"},
    [K_ISO] = {"iso8608", "class,length,seed,coherence,track"},
    [K_FILE] = {"file", "path,track"},
};
#define N_KINDS ((int)(sizeof kinds / sizeof kinds[0]))

/* The keys of each kind into p (the road-independent part of jn_road_add). */
static int parse_kind(spec *ps, profile *p, double *gd0, uint64_t *seed, double *coherence) {
  int track = 2, delay = 0, st = JN_OK;
  if ((st = spec_word(ps, "track", "left,right,both", &track))) return st;
  p->tracks = track == 2 ? 3u : 1u << track;
  if ((st = spec_word(ps, "delay", "no,yes", &delay))) return st;
  p->delay = delay;
  switch (p->kind) {
  case K_STEP:
  case K_RAMP:
  case K_HALF_SINE:
    if ((st = spec_length(ps, "height", Q_ANY, 1, &p->h)) ||
        (st = spec_length(ps, "at", Q_ANY, 0, &p->at)))
      return st;
    if (p->kind != K_STEP) st = spec_length(ps, "length", Q_POSITIVE, 1, &p->len);
    return st;
  case K_POTHOLE:
    if ((st = spec_length(ps, "depth", Q_POSITIVE, 1, &p->h)) ||
        (st = spec_length(ps, "length", Q_POSITIVE, 1, &p->len)) ||
        (st = spec_length(ps, "at", Q_ANY, 0, &p->at)))
      return st;
    p->h = -p->h; /* a pothole goes down */
    return JN_OK;
  case K_SINE: {
    int has_w = spec_get(ps, "wavelength") != NULL, has_f = spec_get(ps, "frequency") != NULL;
    if (has_w == has_f)
      return jn_fail(ps->ctx, JN_ERR_INPUT,
                     "road 'sine': give wavelength= (in distance) or frequency= (in time), %s",
                     has_w ? "not both" : "one of them");
    p->in_time = has_f;
    if ((st = spec_length(ps, "amplitude", Q_NONNEG, 1, &p->amp))) return st;
    if (has_w) return spec_length(ps, "wavelength", Q_POSITIVE, 1, &p->wl);
    return spec_number(ps, "frequency", Q_POSITIVE, &p->freq);
  }
  case K_CHIRP:
    p->in_time = 1;
    if ((st = spec_length(ps, "amplitude", Q_NONNEG, 1, &p->amp)) ||
        (st = spec_number(ps, "f0", Q_POSITIVE, &p->f0)) ||
        (st = spec_number(ps, "f1", Q_POSITIVE, &p->f1)))
      return st;
    return spec_number(ps, "duration", Q_POSITIVE, &p->dur);
  case K_ISO: {
    const char *c = spec_get(ps, "class"), *sd = spec_get(ps, "seed");
    int ci = c && c[1] == '\0' ? toupper((unsigned char)c[0]) - 'A' : -1;
    if (!c) return jn_fail(ps->ctx, JN_ERR_INPUT, "road 'iso8608': class= is missing");
    if (ci < 0 || ci > 7)
      return jn_fail(ps->ctx, JN_ERR_INPUT, "road 'iso8608': class=%s: not one of A .. H", c);
    *gd0 = 16e-6 * pow(4.0, ci); /* Gd(n0) of the class mean, x4 per class */
    if (sd) {
      char *end;
      errno = 0;
      unsigned long long v = strtoull(sd, &end, 10);
      if (!isdigit((unsigned char)*sd) || *end || errno)
        return jn_fail(ps->ctx, JN_ERR_INPUT,
                       "road 'iso8608': seed=%s: not a whole number 0 .. 2^64 - 1", sd);
      *seed = v;
    }
    *coherence = 0.0;
    if ((st = spec_quantity(ps, "coherence", JN_UNIT_NONE, Q_NONNEG, 0, coherence))) return st;
    if (*coherence > 1.0)
      return jn_fail(ps->ctx, JN_ERR_INPUT, "road 'iso8608': coherence=%s: must be in [0, 1]",
                     spec_get(ps, "coherence"));
    return spec_length(ps, "length", Q_POSITIVE, 1, &p->len);
  }
  default: /* K_FILE */
    if (!spec_get(ps, "path"))
      return jn_fail(ps->ctx, JN_ERR_INPUT, "road 'file': path= is missing");
    return JN_OK;
  }
}

static void profile_free(jn_ctx *ctx, profile *p) {
  jn_dealloc(ctx, p->s);
  for (int t = 0; t < 2; t++) {
    jn_dealloc(ctx, p->v[t]);
    jn_dealloc(ctx, p->d[t]);
  }
  memset(p, 0, sizeof *p);
}

int jn_road_add(jn_road *road, const char *text) {
  jn_ctx *ctx = road->ctx;
  profile p;
  spec ps;
  double gd0 = 0.0, coherence = 0.0;
  uint64_t seed = 1;
  int status = JN_OK;
  memset(&p, 0, sizeof p);
  memset(&ps, 0, sizeof ps);
  ps.ctx = ctx;
  char *buf = text ? jn_strdup(ctx, text) : NULL;
  if (!buf) return text ? JN_ERR_NOMEM : jn_fail(ctx, JN_ERR_INPUT, "road: no profile given");
  char *colon = strchr(buf, ':'), *rest = colon ? colon + 1 : buf + strlen(buf);
  if (colon) *colon = '\0';
  char *kind = trim(buf);
  p.kind = -1;
  for (int k = 0; k < N_KINDS; k++)
    if (strcmp(kind, kinds[k].name) == 0) p.kind = k;
  if (p.kind < 0) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "road: '%s' is not a profile (step, ramp, half-sine, pothole, sine, chirp, "
                     "iso8608, file)",
                     kind);
    goto cleanup;
  }
  ps.kind = kinds[p.kind].name;
  ps.allowed = kinds[p.kind].keys;
  if ((status = spec_split(&ps, rest)) || (status = parse_kind(&ps, &p, &gd0, &seed, &coherence)))
    goto cleanup;
  if (p.kind == K_ISO) status = iso_build(ctx, &p, gd0, seed, coherence);
  if (p.kind == K_FILE) status = file_load(ctx, &p, spec_get(&ps, "path"));
  if (status != JN_OK) goto cleanup;
  if (road->n == road->cap) {
    int nc = road->cap ? 2 * road->cap : 4;
    profile *np = jn_realloc(ctx, road->p, (size_t)nc * sizeof *np);
    if (!np) {
      status = JN_ERR_NOMEM;
      goto cleanup;
    }
    road->p = np;
    road->cap = nc;
  }
  road->p[road->n++] = p;
  memset(&p, 0, sizeof p); /* the road owns its arrays now */
cleanup:
  profile_free(ctx, &p);
  jn_dealloc(ctx, buf);
  return status;
}

/* ---- the road ---- */

int jn_road_create(jn_ctx *ctx, jn_road **out) {
  *out = NULL;
  jn_road *r = jn_calloc(ctx, 1, sizeof *r);
  if (!r) return JN_ERR_NOMEM;
  r->ctx = ctx;
  *out = r;
  return JN_OK;
}

void jn_road_free(jn_road *road) {
  if (!road) return;
  for (int i = 0; i < road->n; i++)
    profile_free(road->ctx, &road->p[i]);
  jn_dealloc(road->ctx, road->p);
  jn_dealloc(road->ctx, road);
}

int jn_road_n_profiles(const jn_road *road) { return road->n; }

int jn_road_needs_speed(const jn_road *road) {
  for (int i = 0; i < road->n; i++)
    if (!road->p[i].in_time || road->p[i].delay) return 1;
  return 0;
}

int jn_road_set_motion(jn_road *road, double speed, double s0) {
  if (!isfinite(speed) || !isfinite(s0))
    return jn_fail(road->ctx, JN_ERR_INPUT, "road: the speed and the start must be finite");
  if (!(speed > 0) && jn_road_needs_speed(road))
    return jn_fail(road->ctx, JN_ERR_INPUT,
                   "road: speed %g m/s: a profile in distance (or with delay=yes) needs a "
                   "speed > 0",
                   speed);
  road->speed = speed;
  road->s0 = s0;
  return JN_OK;
}

/* Height and slope of one profile at x (a distance, or a time for profiles in time). */
static void profile_eval(const profile *p, int t, double x, double *r, double *dr) {
  double u = x - p->at;
  *r = *dr = 0.0;
  switch (p->kind) {
  case K_STEP: *r = u >= 0 ? p->h : 0.0; return;
  case K_RAMP:
    if (u >= p->len)
      *r = p->h;
    else if (u >= 0)
      *r = p->h * u / p->len, *dr = p->h / p->len;
    return;
  case K_HALF_SINE:
    if (u >= 0 && u <= p->len) {
      double w = JN_PI / p->len;
      *r = p->h * sin(w * u), *dr = p->h * w * cos(w * u);
    }
    return;
  case K_POTHOLE: /* h = -depth */
    if (u >= 0 && u <= p->len) {
      double w = 2 * JN_PI / p->len;
      *r = p->h * (1 - cos(w * u)) / 2, *dr = p->h * w * sin(w * u) / 2;
    }
    return;
  case K_SINE: {
    double w = 2 * JN_PI * (p->in_time ? p->freq : 1.0 / p->wl);
    *r = p->amp * sin(w * x), *dr = p->amp * w * cos(w * x);
    return;
  }
  case K_CHIRP:
    if (x >= 0 && x <= p->dur) {
      double k = (p->f1 - p->f0) / p->dur, ph = 2 * JN_PI * (p->f0 * x + 0.5 * k * x * x);
      *r = p->amp * sin(ph), *dr = p->amp * cos(ph) * 2 * JN_PI * (p->f0 + k * x);
    }
    return;
  case K_ISO: iso_eval(p, t, x, r, dr); return;
  default: file_eval(p, t, x, r, dr); return;
  }
}

void jn_road_at(const jn_road *road, int track, double offset, double t, double *r, double *rdot) {
  double s = road->s0 + road->speed * t - offset;
  *r = *rdot = 0.0;
  if (track != JN_TRACK_LEFT && track != JN_TRACK_RIGHT) return; /* no such track: no road */
  for (int i = 0; i < road->n; i++) {
    const profile *p = &road->p[i];
    double h, d;
    if (!(p->tracks & (1u << track))) continue;
    if (p->in_time) {
      profile_eval(p, track, p->delay && road->speed > 0 ? t - offset / road->speed : t, &h, &d);
      *rdot += d;
    } else {
      profile_eval(p, track, s, &h, &d);
      *rdot += d * road->speed;
    }
    *r += h;
  }
}

/* The features (jumps and kinks) of p, in its own variable x: calls add(x) for each. */
typedef struct {
  double *t;
  long n, cap;
  double t0, t1, scale, shift; /* t = x * scale + shift */
} stops;

static void stop_add(stops *st, double x) {
  double t = x * st->scale + st->shift;
  if (!(t > st->t0 && t < st->t1)) return;
  if (st->t && st->n < st->cap) st->t[st->n] = t;
  st->n++;
}

static void profile_stops(const profile *p, stops *st) {
  switch (p->kind) {
  case K_STEP: stop_add(st, p->at); return;
  case K_RAMP:
  case K_HALF_SINE:
  case K_POTHOLE:
    stop_add(st, p->at);
    stop_add(st, p->at + p->len);
    return;
  case K_CHIRP:
    stop_add(st, 0.0);
    stop_add(st, p->dur);
    return;
  case K_FILE:
    for (long i = 0; i < p->n; i++)
      stop_add(st, p->s[i]);
    return;
  default: return; /* sine, iso8608: smooth */
  }
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Every stop of the wheel in (t0, t1) with st.t == NULL counts them; with st.t set, fills. */
static void collect(const jn_road *road, int track, double offset, stops *st) {
  for (int i = 0; i < road->n; i++) {
    const profile *p = &road->p[i];
    if (!(p->tracks & (1u << track))) continue;
    if (p->in_time) {
      st->scale = 1.0;
      st->shift = p->delay ? offset / road->speed : 0.0;
    } else {
      if (!(road->speed > 0)) continue; /* standing still: no feature is ever reached */
      st->scale = 1.0 / road->speed;
      st->shift = (offset - road->s0) / road->speed;
    }
    profile_stops(p, st);
  }
}

int jn_road_stop_times(const jn_road *road, int track, double offset, double t0, double t1,
                       double *times, long cap, long *n) {
  stops st = {NULL, 0, 0, t0, t1, 1.0, 0.0};
  *n = 0;
  if (track != JN_TRACK_LEFT && track != JN_TRACK_RIGHT)
    return jn_fail(road->ctx, JN_ERR_INPUT, "road: track %d is neither left nor right", track);
  collect(road, track, offset, &st);
  if (st.n == 0) return JN_OK;
  st.cap = st.n;
  st.n = 0;
  if (!(st.t = jn_calloc(road->ctx, (size_t)st.cap, sizeof *st.t))) return JN_ERR_NOMEM;
  collect(road, track, offset, &st);
  qsort(st.t, (size_t)st.n, sizeof *st.t, cmp_double);
  long m = 0;
  for (long i = 0; i < st.n; i++)
    if (m == 0 || st.t[i] != st.t[m - 1]) st.t[m++] = st.t[i];
  for (long i = 0; i < m && i < cap; i++)
    times[i] = st.t[i];
  *n = m;
  jn_dealloc(road->ctx, st.t);
  return JN_OK;
}
