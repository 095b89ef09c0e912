/* A branch bit vector as text (jounce/system.h): the one way every command reads and writes a
 * branch, whatever the number of guards, so that a model with 200 piecewise dampers names
 * its branches the way the quarter car does. */
#include <stdio.h>
#include <string.h>

#include "jounce/system.h"

static int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

int jn_bits_parse(const char *text, int n_guards, jn_bits *bits) {
  int words = n_guards > 0 ? JN_BITS_WORDS(n_guards) : 1;
  memset(bits, 0, (size_t)words * sizeof *bits);
  if (!text || !*text) return JN_ERR_INPUT;
  if (text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    const char *end = text + strlen(text), *p = end;
    if (end == text + 2) return JN_ERR_INPUT;
    for (int j = 0; p > text + 2; j += 4) {
      int d = hex_digit(*--p);
      if (d < 0) return JN_ERR_INPUT;
      for (int b = 0; b < 4; b++)
        if ((d >> b) & 1) {
          if (j + b >= n_guards) return JN_ERR_INPUT;
          bits[(j + b) >> 6] |= (jn_bits)1 << ((j + b) & 63);
        }
    }
    return JN_OK;
  }
  jn_bits v = 0;
  for (const char *p = text; *p; p++) {
    if (*p < '0' || *p > '9' || v > (UINT64_MAX - 9) / 10) return JN_ERR_INPUT;
    v = 10 * v + (jn_bits)(*p - '0');
  }
  if (n_guards < 64 && v >> n_guards) return JN_ERR_INPUT;
  bits[0] = v;
  return JN_OK;
}

int jn_bits_format(const jn_bits *bits, int n_guards, char *buf, size_t len) {
  int words = n_guards > 0 ? JN_BITS_WORDS(n_guards) : 1, top = -1;
  for (int j = 0; j < 64 * words; j++)
    if (JN_BITS_GET(bits, j)) top = j;
  if (top < 30) return snprintf(buf, len, "%d", (int)bits[0]);
  int digits = top / 4 + 1;
  size_t need = (size_t)digits + 2;
  for (size_t i = 0; len > 0 && i < need && i + 1 < len; i++) {
    if (i < 2) {
      buf[i] = "0x"[i];
      continue;
    }
    int j = 4 * (digits - 1 - (int)(i - 2)), d = 0;
    for (int b = 0; b < 4; b++)
      d |= (j + b < 64 * words ? JN_BITS_GET(bits, j + b) : 0) << b;
    buf[i] = "0123456789abcdef"[d];
  }
  if (len > 0) buf[need < len ? need : len - 1] = '\0';
  return (int)need;
}
