/* Status values: every fallible function returns one; main decides to exit.
 * code 0 = ok, 1 = runtime failure (I/O, solver), 2 = bad input (scenario, CLI).
 * The message says what was wrong and where (file:line, key, value, range). */
#ifndef CURIEPEND_STATUS_H
#define CURIEPEND_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

enum {
    CPD_OK = 0,
    CPD_ERR_RUNTIME = 1, /* I/O, solver failure, out of memory */
    CPD_ERR_INPUT = 2    /* bad scenario value, bad command line, bad input file */
};

typedef struct cpd_status {
    int code;      /* CPD_OK, CPD_ERR_RUNTIME or CPD_ERR_INPUT; doubles as the exit status */
    char msg[512]; /* human-readable, empty when ok */
} cpd_status;

/* An ok status. */
cpd_status cpd_ok(void);

/* A failed status with a printf-style message. */
cpd_status cpd_error(int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#ifdef __cplusplus
}
#endif
#endif
