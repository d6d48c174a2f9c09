#include "grid_images.h"

int cpd_test_z_image(const cpd_grid *g, int i)
{
    if (i == 0)
        return 0;
    const int sh = 1 + (i - 1) / g->nshell, l = (i - 1) % g->nshell;
    if (l == 0 || l == g->nshell - 1)
        return cpd_grid_pole(g, sh, l == 0);
    const int j = 1 + (l - 1) / g->nphi, k = (l - 1) % g->nphi;
    return cpd_grid_ring(g, sh, g->ngamma - 1 - j, k);
}

int cpd_test_x_image(const cpd_grid *g, int i)
{
    if (i == 0)
        return 0;
    const int sh = 1 + (i - 1) / g->nshell, l = (i - 1) % g->nshell;
    if (l == 0 || l == g->nshell - 1)
        return i;
    const int j = 1 + (l - 1) / g->nphi, k = (l - 1) % g->nphi;
    return cpd_grid_ring(g, sh, j, (g->nphi / 2 - k + g->nphi) % g->nphi);
}
