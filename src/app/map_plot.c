#include "map_plot.h"

cpd_status map_plot_write(const char *path, const cpd_map_grid *g, const map_figures *fig)
{
    (void)g, (void)fig;
    return cpd_error(CPD_ERR_RUNTIME, "%s: map figures are not built yet", path);
}
