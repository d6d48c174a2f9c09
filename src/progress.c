/* placeholder: progress */
typedef int cpd_placeholder_progress;
