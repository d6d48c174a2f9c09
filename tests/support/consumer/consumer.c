/* A program outside the tree, built against an installed curiepend (tests/cli/cli_install.sh):
 * the paper's default scenario -> model -> state -> one coupled step, using all three
 * libraries (core: the step; io: the trace header; render: whether frames are available).
 * Prints "version V", the trace header, then "step 1 t_s=... theta_deg=...". */
#include <stdio.h>

#include "curiepend/step.h"
#include "curiepend/render.h"
#include "curiepend/trace_csv.h"
#include "curiepend/version.h"

int main(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    cpd_status st = cpd_model_create(&sc, &m);
    if (st.code) {
        fprintf(stderr, "consumer: %s\n", st.msg);
        return st.code;
    }
    cpd_state s;
    st = cpd_state_create(&m, &s);
    if (!st.code)
        st = cpd_step(&m, &s);
    if (st.code) {
        fprintf(stderr, "consumer: %s\n", st.msg);
        cpd_model_destroy(&m);
        return st.code;
    }
    printf("version %s\n", CPD_VERSION);
    printf("header %s\n", cpdio_trace_header());
    printf("render %d\n", cpdr_available());
    printf("step %ld t_s=%.6f theta_deg=%.9f\n", s.step, s.t_s,
           s.theta_rad * (180.0 / 3.14159265358979323846));
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return 0;
}
