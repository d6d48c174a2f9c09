/* Shared by the libFuzzer targets: abort with a message (libFuzzer reports it as a
 * crash and keeps the input), a per-process temporary file, the scenario as text. */
#ifndef CPD_FUZZ_UTIL_H
#define CPD_FUZZ_UTIL_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "curiepend/scenario.h"

#define FUZZ_REQUIRE(cond, ...)                                    \
    do {                                                           \
        if (!(cond)) {                                             \
            fprintf(stderr, "fuzz invariant broken: %s: ", #cond); \
            fprintf(stderr, __VA_ARGS__);                          \
            fputc('\n', stderr);                                   \
            abort();                                               \
        }                                                          \
    } while (0)

/* write data to /tmp/cpd_fuzz_<tag>.<pid>; returns the path (static per tag) */
static inline const char *fuzz_file(const char *tag, char *path, size_t n, const uint8_t *data, size_t size)
{
    snprintf(path, n, "/tmp/cpd_fuzz_%s.%ld", tag, (long)getpid());
    FILE *f = fopen(path, "wb");
    FUZZ_REQUIRE(f != NULL, "cannot create %s", path);
    FUZZ_REQUIRE(fwrite(data, 1, size, f) == size && fclose(f) == 0, "cannot write %s", path);
    return path;
}

/* the scenario as INI text (malloc'ed, NUL-terminated) */
static inline char *fuzz_scenario_text(const cpd_scenario *sc, size_t *len)
{
    char *buf = NULL;
    FILE *m = open_memstream(&buf, len);
    FUZZ_REQUIRE(m != NULL, "open_memstream");
    cpd_scenario_write(sc, m);
    fclose(m);
    return buf;
}

/* the message is one printable line (no raw input bytes) */
static inline int fuzz_printable(const char *msg)
{
    for (const unsigned char *p = (const unsigned char *)msg; *p; p++)
        if (*p < 0x20 && *p != '\t')
            return 0;
    return msg[0] != '\0';
}

#endif
