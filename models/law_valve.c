/* The "valve" damper law: a multi-stage damper, piecewise linear in V and continuous, as a
 * bleed orifice then one or two blow-off stages open: on side b (compression V < 0, rebound
 * V >= 0) slope c1[b] up to the knee |V| = knee[b][0], slope[b][0] up to |V| = knee[b][1],
 * slope[b][1] beyond. Its guards are V = 0 (the side) and one per knee, V = -knee (compression)
 * or V = +knee (rebound); in each state it decodes to d0 + c V, the stage's slope and the
 * intercept that makes the law continuous at the knee below it. Registered by one line in the
 * law table (models/laws.c); everything else follows from the decoded law. */
#include "models/kernel.h"

#include <math.h>

/* The knees of side b: 0, 1 or 2. */
static int n_knees(const jn_law *law, int b) {
  return (law->knee[b][0] > 0) + (law->knee[b][1] > 0);
}

static const char *check(const jn_law *law) {
  if (law->c3[0] != 0 || law->c3[1] != 0) return "no cubic term";
  for (int b = 0; b < 2; b++) {
    for (int i = 0; i < 2; i++)
      if (!isfinite(law->knee[b][i]) || law->knee[b][i] < 0 || !isfinite(law->slope[b][i]) ||
          law->slope[b][i] < 0)
        return "knees and slopes must be finite and >= 0";
    if (law->knee[b][1] > 0 && !(law->knee[b][0] > 0 && law->knee[b][1] > law->knee[b][0]))
      return "a second knee needs a first one below it";
    for (int i = n_knees(law, b); i < 2; i++)
      if (law->slope[b][i] != 0) return "a stage's slope needs the knee it starts at";
  }
  return NULL;
}

static const char *const suffix[2][2] = {{"knee1_compression", "knee2_compression"},
                                         {"knee1_rebound", "knee2_rebound"}};
static const char *const label[2][2] = {{"beyond compression knee 1", "beyond compression knee 2"},
                                        {"beyond rebound knee 1", "beyond rebound knee 2"}};

/* V = 0, then the compression knees (g = -V - knee >= 0 beyond), then the rebound knees. */
static int guards(const jn_law *law, jn_guard *out) {
  int n = jn_law_damper_guard(law, out);
  for (int b = 0; b < 2; b++)
    for (int i = 0; i < n_knees(law, b); i++)
      out[n++] =
          (jn_guard){JN_GUARD_ON_V, 0,           1,  b ? 1.0 : -1.0, law->knee[b][i], JN_GUARD_KNEE,
                     suffix[b][i],  label[b][i], 0.0};
  return n;
}

static void decode(const jn_law *law, unsigned state, jn_elaw *out) {
  int side = state & 1u, nk0 = n_knees(law, 0), stage = 0;
  /* this side's knee bits; the other side's cannot be set where this side is */
  unsigned knees = side ? state >> (1 + nk0) : state >> 1;
  for (int i = 0; i < n_knees(law, side); i++)
    if ((knees >> i) & 1u) stage = i + 1;
  double s = side ? 1.0 : -1.0, c = law->c1[side], F = 0.0, v = 0.0;
  /* walk the stages up to this one: F the force magnitude at the knee |V| = v */
  for (int i = 0; i < stage; i++) {
    F += c * (law->knee[side][i] - v);
    v = law->knee[side][i];
    c = law->slope[side][i];
  }
  /* F(V) = s (F + c (|V| - v)) = c V + s (F - c v) on this side */
  out->c1 = c;
  out->c3 = 0.0;
  out->d0 += s * (F - c * v);
}

/* Linear: the bleed slopes' mean, as every piecewise damper's twin. */
static void linearize(jn_law *law) {
  double mean = 0.5 * (law->c1[0] + law->c1[1]);
  law->damper = JN_DAMPER_LINEAR;
  law->c1[0] = law->c1[1] = mean;
  for (int b = 0; b < 2; b++)
    law->knee[b][0] = law->knee[b][1] = law->slope[b][0] = law->slope[b][1] = 0.0;
}

/* Per side the bleed slope, then optionally the first knee with its slope, and beyond it the
 * second knee with its slope (a knee needs its slope, a second knee the first one below it). */
#define SIDE_KEYS(b, side)                                                                         \
  JN_LAW_KEY("c1_" side, "N s/m", "bleed slope in " side, c1[b], JN_LK_REQUIRED),                  \
      JN_LAW_KEY("knee1_" side, "m/s", "|V| where the first stage opens", knee[b][0],              \
                 JN_LK_POSITIVE),                                                                  \
      JN_LAW_KEY_AFTER("slope2_" side, "N s/m", "slope beyond knee 1", slope[b][0],                \
                       JN_LK_REQUIRED, "knee1_" side, NULL),                                       \
      JN_LAW_KEY_AFTER("knee2_" side, "m/s", "|V| where the second stage opens", knee[b][1],       \
                       JN_LK_POSITIVE | JN_LK_STRICT, "knee1_" side, "knee1_" side),               \
      JN_LAW_KEY_AFTER("slope3_" side, "N s/m", "slope beyond knee 2", slope[b][1],                \
                       JN_LK_REQUIRED, "knee2_" side, NULL)
static const jn_law_keydef keys[] = {SIDE_KEYS(0, "compression"), SIDE_KEYS(1, "rebound"),
                                     JN_LAW_KEYS_END};

const jn_law_kind jn_law_valve = {"valve", check, guards, decode, linearize, keys, JN_REF_NONE};
