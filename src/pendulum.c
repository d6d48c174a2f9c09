/* placeholder: pendulum */
typedef int cpd_placeholder_pendulum;
