/* The export macro: JN_API marks a function as part of libjounce's public interface. The
 * library is compiled with -fvisibility=hidden, so a function without JN_API (the helpers that
 * core/, switching/, models/ and analysis/ share among themselves) stays inside libjounce.so,
 * and `nm -D` lists exactly the functions the public headers declare (the ctest
 * public_symbols checks this). Every new public function needs JN_API. */
#ifndef JOUNCE_EXPORT_H
#define JOUNCE_EXPORT_H

#if defined(__GNUC__) || defined(__clang__)
#define JN_API __attribute__((visibility("default")))
#else
#define JN_API
#endif

#endif
