/* Test-only crash points (curiepend/fault.h). */
#include "curiepend/fault.h"

#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

int cpdio_fault_due(const char *site)
{
    const char *spec = getenv("CURIEPEND_FAULT_KILL");
    if (!spec)
        return 0;
    const size_t n = strlen(site);
    if (strncmp(spec, site, n) != 0 || spec[n] != ':')
        return 0;
    /* the one piece of process-wide mutable state: how often the site was passed (the
     * frame site runs on the PNG worker thread, hence atomic) */
    static atomic_long passes;
    return atomic_fetch_add(&passes, 1) + 1 == atol(spec + n + 1);
}

void cpdio_fault_point(const char *site)
{
    if (cpdio_fault_due(site))
        raise(SIGKILL);
}
