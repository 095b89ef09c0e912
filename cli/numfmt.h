/* Fast printf "%.15g" for the CSV writers (cli/numfmt.c): the same characters as the C
 * library's, made with integer arithmetic. A trajectory's rows are most of what `jounce
 * simulate` does in a whole process (glibc's exact decimal conversion took two thirds of the
 * instructions of the full car's 5 s run with 1000 rows). */
#ifndef JOUNCE_CLI_NUMFMT_H
#define JOUNCE_CLI_NUMFMT_H

/* Writes x as printf("%.15g", x) would into out and returns the length; out has at least 32
 * bytes, any of which it may write (fixed-size copies). */
int cli_fmt_g15(double x, char *out);

#endif
