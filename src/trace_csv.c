/* placeholder: trace_csv */
typedef int cpd_placeholder_trace_csv;
