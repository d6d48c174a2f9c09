#include "curiepend/status.h"

#include <stdarg.h>
#include <stdio.h>

cpd_status cpd_ok(void)
{
    cpd_status s = { CPD_OK, "" };
    return s;
}

cpd_status cpd_error(int code, const char *fmt, ...)
{
    cpd_status s;
    va_list ap;
    s.code = code;
    va_start(ap, fmt);
    vsnprintf(s.msg, sizeof s.msg, fmt, ap);
    va_end(ap);
    return s;
}
