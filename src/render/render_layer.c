/* The static layer's bookkeeping (render_layer.h): the static lists and their layers,
 * the dirty rectangles, and what is drawn in each. No GL header. */
#include "render_layer.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

cpd_status cpdr_layer_init(cpdr_layer *c, const cpdr_batch *b)
{
    memset(c, 0, sizeof *c);
    c->w = b->w;
    c->h = b->h;
    return cpd_ok();
}

static void key_free(cpdr_layer_key *k)
{
    free(k->flat);
    free(k->text);
    memset(k, 0, sizeof *k);
}

void cpdr_layer_free(cpdr_layer *c)
{
    key_free(&c->cur);
    key_free(&c->prev);
    for (int i = 0; i < CPDR_LAYER_SLOTS; i++) {
        key_free(&c->slot[i].key);
        free(c->slot[i].px);
    }
    free(c->sub_flat);
    free(c->sub_text);
    memset(c, 0, sizeof *c);
}

/* grow *p (elements of size sz, capacity *cap) to hold n; 0 when out of memory */
static int grow(void **p, int *cap, int n, size_t sz)
{
    if (n <= *cap)
        return 1;
    const int nc = n > 2 * *cap ? n : 2 * *cap;
    void *q = realloc(*p, (size_t)nc * sz);
    if (!q)
        return 0;
    *p = q;
    *cap = nc;
    return 1;
}

static int key_reserve(cpdr_layer_key *k, int nflat, int ntext)
{
    return grow((void **)&k->flat, &k->cap_flat, nflat, sizeof *k->flat) &&
           grow((void **)&k->text, &k->cap_text, ntext, sizeof *k->text);
}

static int key_copy(cpdr_layer_key *dst, const cpdr_layer_key *src)
{
    if (!key_reserve(dst, src->nflat, src->ntext))
        return 0;
    memcpy(dst->flat, src->flat, (size_t)src->nflat * sizeof *src->flat);
    memcpy(dst->text, src->text, (size_t)src->ntext * sizeof *src->text);
    dst->nflat = src->nflat;
    dst->ntext = src->ntext;
    dst->nparts = src->nparts;
    memcpy(dst->moving, src->moving, sizeof dst->moving);
    memcpy(dst->flat0, src->flat0, sizeof dst->flat0);
    memcpy(dst->text0, src->text0, sizeof dst->text0);
    memcpy(dst->box, src->box, sizeof dst->box);
    return 1;
}

/* the vertex structs have no padding, so equal bytes are equal draws */
_Static_assert(sizeof(cpdr_flat_vtx) == 12 && sizeof(cpdr_text_vtx) == 20, "vertex structs without padding");

/* the same parts, static or moving, in the same order */
static int same_parts(const cpdr_layer_key *a, const cpdr_layer_key *e)
{
    return a->nparts == e->nparts && memcmp(a->moving, e->moving, (size_t)a->nparts) == 0;
}

/* part p static in both a and e, with the same vertices */
static int part_equal(const cpdr_layer_key *a, const cpdr_layer_key *e, int p)
{
    if (p >= a->nparts || p >= e->nparts || a->moving[p] || e->moving[p])
        return 0;
    const int nf = a->flat0[p + 1] - a->flat0[p], nt = a->text0[p + 1] - a->text0[p];
    return nf == e->flat0[p + 1] - e->flat0[p] && nt == e->text0[p + 1] - e->text0[p] &&
           memcmp(a->flat + a->flat0[p], e->flat + e->flat0[p], (size_t)nf * sizeof *a->flat) == 0 &&
           memcmp(a->text + a->text0[p], e->text + e->text0[p], (size_t)nt * sizeof *a->text) == 0;
}

static int key_equal(const cpdr_layer_key *a, const cpdr_layer_key *e)
{
    if (!same_parts(a, e) || a->nflat != e->nflat || a->ntext != e->ntext)
        return 0;
    for (int p = 0; p < a->nparts; p++)
        if (!a->moving[p] && !part_equal(a, e, p))
            return 0;
    return 1;
}

/* (plain comparisons: fminf and fmaxf are library calls here, and a vertex is never NaN) */
static inline void box_add(float box[4], float x, float y)
{
    box[0] = x < box[0] ? x : box[0];
    box[1] = y < box[1] ? y : box[1];
    box[2] = x > box[2] ? x : box[2];
    box[3] = y > box[3] ? y : box[3];
}

/* one vertex list of the batch (n vertices of sz bytes, x and y their first two floats,
 * part[i] each one's part): every part's start in the key's static copy (k0) and in the
 * batch (b0), every part's box, and the static vertices copied into kept (*nkept of them);
 * -1 when the parts are not in order. Inlined per list, so sz is a constant there. */
static inline __attribute__((always_inline)) int part_list(const void *v, size_t sz, const uint8_t *part,
                                                           int n, cpdr_layer_key *k, int *k0, int *b0,
                                                           void *kept, int *nkept)
{
    int p = 0;
    k0[0] = b0[0] = 0;
    for (int i = 0; i < n; i++) {
        const int q = part[i];
        if (q < p || q >= k->nparts)
            return -1;
        for (; p < q; p++)
            k0[p + 1] = *nkept, b0[p + 1] = i;
        const char *vi = (const char *)v + (size_t)i * sz;
        float xy[2];
        memcpy(xy, vi, sizeof xy);
        box_add(k->box[q], xy[0], xy[1]);
        if (!k->moving[q])
            memcpy((char *)kept + (size_t)(*nkept)++ * sz, vi, sz);
    }
    for (; p < k->nparts; p++)
        k0[p + 1] = *nkept, b0[p + 1] = n;
    return 1;
}

/* the batch's static vertices in order, their parts and every part's box, into c->cur;
 * 0 when out of memory, -1 when the parts are not in order (a bug: then no layer) */
static int static_lists(cpdr_layer *c, const cpdr_batch *b)
{
    cpdr_layer_key *k = &c->cur;
    if (!key_reserve(k, b->flat_n, b->text_n))
        return 0;
    k->nflat = k->ntext = 0;
    k->nparts = b->nparts;
    memcpy(k->moving, b->part_moving, (size_t)b->nparts);
    for (int p = 0; p < b->nparts; p++) {
        k->box[p][0] = k->box[p][1] = INFINITY;
        k->box[p][2] = k->box[p][3] = -INFINITY;
    }
    if (part_list(b->flat, sizeof *b->flat, b->flat_part, b->flat_n, k, k->flat0, c->bflat0, k->flat,
                  &k->nflat) < 0)
        return -1;
    return part_list(b->text, sizeof *b->text, b->text_part, b->text_n, k, k->text0, c->btext0, k->text,
                     &k->ntext);
}

static int box_to_rect(const cpdr_layer *c, const float box[4], cpdr_layer_rect *out)
{
    if (!(box[2] >= box[0]) || !(box[3] >= box[1]))
        return 0;
    memset(out, 0, sizeof *out);
    out->x0 = (int)fmax(floor(box[0]) - 1.0, 0.0);
    out->y0 = (int)fmax(floor(box[1]) - 1.0, 0.0);
    out->x1 = (int)fmin(ceil(box[2]) + 1.0, c->w);
    out->y1 = (int)fmin(ceil(box[3]) + 1.0, c->h);
    return out->x1 > out->x0 && out->y1 > out->y0;
}

static int rects_touch(const cpdr_layer_rect *a, const cpdr_layer_rect *e)
{
    return a->x0 <= e->x1 && e->x0 <= a->x1 && a->y0 <= e->y1 && e->y0 <= a->y1;
}

static long rect_area(const cpdr_layer_rect *a)
{
    return (long)(a->x1 - a->x0) * (a->y1 - a->y0);
}

/* merge touching rectangles whose bounding box is no larger than the two apart (so the
 * bands around a disc stay apart) until no such pair is left; the count. They may still
 * overlap (disjoint_rects). */
static int merge_rects(cpdr_layer_rect *r, int n)
{
    for (int again = 1; again;) {
        again = 0;
        for (int i = 0; i < n && !again; i++)
            for (int j = i + 1; j < n && !again; j++) {
                if (!rects_touch(&r[i], &r[j]))
                    continue;
                cpdr_layer_rect u = r[i];
                u.x0 = r[i].x0 < r[j].x0 ? r[i].x0 : r[j].x0;
                u.y0 = r[i].y0 < r[j].y0 ? r[i].y0 : r[j].y0;
                u.x1 = r[i].x1 > r[j].x1 ? r[i].x1 : r[j].x1;
                u.y1 = r[i].y1 > r[j].y1 ? r[i].y1 : r[j].y1;
                if (rect_area(&u) > rect_area(&r[i]) + rect_area(&r[j]))
                    continue;
                r[i] = u;
                r[j] = r[--n];
                again = 1;
            }
    }
    return n;
}

/* the pieces of a minus e (at most 4) into out; their count */
static int rect_minus(const cpdr_layer_rect *a, const cpdr_layer_rect *e, cpdr_layer_rect *out)
{
    if (e->x0 >= a->x1 || a->x0 >= e->x1 || e->y0 >= a->y1 || a->y0 >= e->y1) {
        out[0] = *a;
        return 1;
    }
    int n = 0;
    const int y0 = a->y0 > e->y0 ? a->y0 : e->y0, y1 = a->y1 < e->y1 ? a->y1 : e->y1;
    if (a->y0 < e->y0)
        out[n] = *a, out[n].y1 = e->y0, n++;
    if (e->y1 < a->y1)
        out[n] = *a, out[n].y0 = e->y1, n++;
    if (a->x0 < e->x0)
        out[n] = *a, out[n].y0 = y0, out[n].y1 = y1, out[n].x1 = e->x0, n++;
    if (e->x1 < a->x1)
        out[n] = *a, out[n].y0 = y0, out[n].y1 = y1, out[n].x0 = e->x1, n++;
    return n;
}

/* The same pixels as r[0..n) in rectangles that do not overlap (render_gl.c clears the
 * target once and draws each rectangle over it, so a pixel in two would be drawn twice):
 * each rectangle less those before it, into out (cap). The count, -1 when more than cap. */
static int disjoint_rects(const cpdr_layer_rect *r, int n, cpdr_layer_rect *out, int cap)
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        cpdr_layer_rect piece[4 * CPDR_LAYER_RECTS_MAX + 4];
        const int room = (int)(sizeof piece / sizeof *piece);
        int np = 1;
        piece[0] = r[i];
        for (int j = 0; j < m && np > 0; j++) {
            cpdr_layer_rect next[4 * CPDR_LAYER_RECTS_MAX + 4];
            int nn = 0;
            for (int k = 0; k < np; k++) {
                if (nn + 4 > room)
                    return -1;
                nn += rect_minus(&piece[k], &out[j], &next[nn]);
            }
            memcpy(piece, next, (size_t)nn * sizeof *next);
            np = nn;
        }
        if (m + np > cap)
            return -1;
        memcpy(&out[m], piece, (size_t)np * sizeof *piece);
        m += np;
    }
    return m;
}

static int floor4(double v)
{
    return 4 * (int)floor(v / 4.0);
}

static int ceil4(double v)
{
    return 4 * (int)ceil(v / 4.0);
}

/* The bands that cover a bob impostor's fragments: its quad (box, vertices) is the square
 * of half-side e = R + 1.5 px around the disc's centre (render_scene_batch.c), and
 * bob.frag keeps only fragments whose centre is within R + 0.5 px of it, so every kept
 * fragment lies within e - 1 of the box's centre. Each band of rows gets the columns
 * within e + 1 of the centre on its row nearest to it, on multiples of 4 pixels, clipped
 * to the frame. The count (at most CPDR_LAYER_BANDS_MAX). */
static int disc_bands(const cpdr_layer *c, const float box[4], cpdr_layer_rect *out)
{
    const double cx = 0.5 * ((double)box[0] + box[2]), cy = 0.5 * ((double)box[1] + box[3]);
    const double e = 0.5 * ((double)box[2] - box[0]) + 1.0;
    const int y_lo = floor4(fmax(cy - e - 1.0, 0.0)), y_hi = ceil4(fmin(cy + e + 1.0, c->h));
    const int rows = ceil4(2.0 * e / CPDR_LAYER_BANDS_PER_DISC) > CPDR_LAYER_BAND_MIN_ROWS
                         ? ceil4(2.0 * e / CPDR_LAYER_BANDS_PER_DISC)
                         : CPDR_LAYER_BAND_MIN_ROWS;
    int n = 0;
    for (int y = y_lo; y < y_hi && n < CPDR_LAYER_BANDS_MAX; y += rows) {
        const int y1 = y + rows < y_hi ? y + rows : y_hi;
        const double dy = cy < y ? y - cy : cy > y1 ? cy - y1 : 0.0;
        if (dy >= e)
            continue;
        const double half = sqrt(e * e - dy * dy);
        cpdr_layer_rect *q = &out[n];
        memset(q, 0, sizeof *q);
        q->x0 = floor4(fmax(cx - half - 1.0, 0.0));
        q->x1 = ceil4(cx + half + 1.0);
        q->x1 = q->x1 < c->w ? q->x1 : c->w;
        q->y0 = y;
        q->y1 = y1 < c->h ? y1 : c->h;
        n += q->x1 > q->x0 && q->y1 > q->y0;
    }
    if (n == CPDR_LAYER_BANDS_MAX) /* a disc taller than the bands: its whole quad */
        return box_to_rect(c, box, out);
    return n;
}

/* the dirty rectangles against layer key `lk` (NULL: a layer of this frame's static parts
 * themselves): every moving part, every bob
 * impostor, and each static part that is not the same part (the same index, static, the
 * same vertices) in the layer, where it is now; and each static part of the layer that is
 * not the same now, where the layer has it. Outside them a pixel is covered by the same
 * static parts in the same order now and in the layer, and by nothing else. Merged. The
 * count, -1 when there are more than CPDR_LAYER_RECTS_MAX; *area = their pixels. The
 * rectangles do not overlap. */
static int dirty_rects(const cpdr_layer *c, const cpdr_batch *b, const cpdr_layer_key *lk,
                       cpdr_layer_rect *out, long *area)
{
    cpdr_layer_rect r[2 * CPDR_PARTS_MAX + CPDR_BOB_DRAWS_MAX * CPDR_LAYER_BANDS_MAX];
    const cpdr_layer_key *k = &c->cur;
    const int np = lk && lk->nparts > k->nparts ? lk->nparts : k->nparts;
    int n = 0;
    for (int p = 0; p < np; p++) {
        const int same = lk && part_equal(k, lk, p);
        if (p < k->nparts && (k->moving[p] || (lk && !same)))
            n += box_to_rect(c, k->box[p], &r[n]);
        if (lk && p < lk->nparts && !lk->moving[p] && !same)
            n += box_to_rect(c, lk->box[p], &r[n]);
    }
    for (int i = 0; i < b->nbob; i++) {
        float q[4] = { INFINITY, INFINITY, -INFINITY, -INFINITY };
        for (int v = 0; v < 6; v++)
            box_add(q, b->bob[6 * b->bob_draw[i].quad + v].x, b->bob[6 * b->bob_draw[i].quad + v].y);
        n += q[2] - q[0] >= CPDR_LAYER_BAND_MIN_PX ? disc_bands(c, q, &r[n]) : box_to_rect(c, q, &r[n]);
    }
    n = disjoint_rects(r, merge_rects(r, n), out, CPDR_LAYER_RECTS_MAX);
    *area = 0;
    for (int i = 0; i < n; i++)
        *area += rect_area(&out[i]);
    return n;
}

/* does the box of vertices (x, y) reach rectangle r? (conservative, as box_to_rect) */
static int reaches(const cpdr_layer_rect *r, float xmin, float ymin, float xmax, float ymax)
{
    return xmax >= r->x0 - 1.0f && xmin <= r->x1 + 1.0f && ymax >= r->y0 - 1.0f && ymin <= r->y1 + 1.0f;
}

static inline float min3(float a, float e, float f)
{
    const float m = a < e ? a : e;
    return m < f ? m : f;
}

static inline float max3(float a, float e, float f)
{
    const float m = a > e ? a : e;
    return m > f ? m : f;
}

#define TRI_BOX(v, i)                                                                                     \
    const float xmin = min3(v[i].x, v[i + 1].x, v[i + 2].x), xmax = max3(v[i].x, v[i + 1].x, v[i + 2].x), \
                ymin = min3(v[i].y, v[i + 1].y, v[i + 2].y), ymax = max3(v[i].y, v[i + 1].y, v[i + 2].y)

/* does part p (its box) reach rectangle r? */
static int part_reaches(const cpdr_layer *c, int p, const cpdr_layer_rect *r)
{
    const float *q = c->cur.box[p];
    return q[2] >= q[0] && reaches(r, q[0], q[1], q[2], q[3]);
}

/* append the flat triangles of [first, end) that reach r, part by part (a part whose box
 * does not reach r is skipped whole); 0 when out of memory */
static int sub_flat(cpdr_layer *c, const cpdr_batch *b, const cpdr_layer_rect *r, int first, int end)
{
    for (int p = 0; p < c->cur.nparts; p++) {
        const int i0 = c->bflat0[p] > first ? c->bflat0[p] : first;
        const int i1 = c->bflat0[p + 1] < end ? c->bflat0[p + 1] : end;
        if (i1 <= i0 || !part_reaches(c, p, r))
            continue;
        for (int i = i0; i + 2 < i1; i += 3) {
            TRI_BOX(b->flat, i);
            if (!reaches(r, xmin, ymin, xmax, ymax))
                continue;
            if (!grow((void **)&c->sub_flat, &c->cap_sub_flat, c->nsub_flat + 3, sizeof *c->sub_flat))
                return 0;
            memcpy(&c->sub_flat[c->nsub_flat], &b->flat[i], 3 * sizeof *b->flat);
            c->nsub_flat += 3;
        }
    }
    return 1;
}

static int sub_text(cpdr_layer *c, const cpdr_batch *b, const cpdr_layer_rect *r)
{
    for (int p = 0; p < c->cur.nparts; p++) {
        const int i0 = c->btext0[p], i1 = c->btext0[p + 1];
        if (i1 <= i0 || !part_reaches(c, p, r))
            continue;
        for (int i = i0; i + 2 < i1; i += 3) {
            TRI_BOX(b->text, i);
            if (!reaches(r, xmin, ymin, xmax, ymax))
                continue;
            if (!grow((void **)&c->sub_text, &c->cap_sub_text, c->nsub_text + 3, sizeof *c->sub_text))
                return 0;
            memcpy(&c->sub_text[c->nsub_text], &b->text[i], 3 * sizeof *b->text);
            c->nsub_text += 3;
        }
    }
    return 1;
}

/* The groups of the rectangles: boxes around them that do not overlap, each rectangle in
 * one (two rectangles whose groups' boxes touch share one, as an inset's bands do), so
 * the flat parts and the text are drawn once per group under its scissor instead of once
 * per rectangle: about 110 k instructions of llvmpipe's per draw call, and a 720p frame
 * has some 30 rectangles with the insets' bands. A pixel of a rectangle still gets, once
 * each and in order, the primitives that reach it; the group's pixels outside its
 * rectangles get whatever, and are not read back. */
static void group_rects(cpdr_layer *c)
{
    c->ngroup = c->nrect;
    memcpy(c->group, c->rect, (size_t)c->nrect * sizeof *c->rect);
    for (int again = 1; again;) {
        again = 0;
        for (int i = 0; i < c->ngroup && !again; i++)
            for (int j = i + 1; j < c->ngroup && !again; j++) {
                cpdr_layer_rect *a = &c->group[i];
                const cpdr_layer_rect *e = &c->group[j];
                if (!rects_touch(a, e))
                    continue;
                a->x0 = a->x0 < e->x0 ? a->x0 : e->x0;
                a->y0 = a->y0 < e->y0 ? a->y0 : e->y0;
                a->x1 = a->x1 > e->x1 ? a->x1 : e->x1;
                a->y1 = a->y1 > e->y1 ? a->y1 : e->y1;
                c->group[j] = c->group[--c->ngroup];
                again = 1;
            }
    }
}

/* what each group draws of the flat parts and the text, and which bobs each rectangle
 * draws, in the batch's order */
static int fill_rects(cpdr_layer *c, const cpdr_batch *b)
{
    group_rects(c);
    c->nsub_flat = c->nsub_text = 0;
    for (int k = 0; k < c->ngroup; k++) {
        cpdr_layer_rect *r = &c->group[k];
        r->under0 = c->nsub_flat;
        if (!sub_flat(c, b, r, 0, b->flat_under))
            return 0;
        r->under1 = r->over0 = c->nsub_flat;
        if (!sub_flat(c, b, r, b->flat_under, b->flat_n))
            return 0;
        r->over1 = c->nsub_flat;
        r->text0 = c->nsub_text;
        if (!sub_text(c, b, r))
            return 0;
        r->text1 = c->nsub_text;
    }
    for (int k = 0; k < c->nrect; k++) {
        cpdr_layer_rect *r = &c->rect[k];
        r->under0 = r->under1 = r->over0 = r->over1 = r->text0 = r->text1 = 0;
        r->bobs = 0;
        for (int i = 0; i < b->nbob; i++) {
            const cpdr_bob_vtx *q = &b->bob[6 * b->bob_draw[i].quad];
            float box[4] = { q[0].x, q[0].y, q[0].x, q[0].y };
            for (int v = 1; v < 6; v++)
                box_add(box, q[v].x, q[v].y);
            if (reaches(r, box[0], box[1], box[2], box[3]))
                r->bobs |= 1u << i;
        }
    }
    return 1;
}

/* the slot a new layer replaces: an empty one, else the least recently used */
static int victim_slot(const cpdr_layer *c)
{
    int v = 0;
    for (int i = 0; i < CPDR_LAYER_SLOTS; i++) {
        if (!c->slot[i].valid)
            return i;
        if (c->slot[i].used < c->slot[v].used)
            v = i;
    }
    return v;
}

static cpd_status oom(void)
{
    return cpd_error(CPD_ERR_RUNTIME, "out of memory (the frame's static layer)");
}

/* the pixels of this frame's static parts that differ from layer key lk and are the same
 * as in the frame before (stale in the layer, and likely to stay so) */
static long stable_stale_area(const cpdr_layer *c, const cpdr_layer_key *lk)
{
    long area = 0;
    for (int p = 0; p < c->cur.nparts; p++) {
        cpdr_layer_rect r;
        if (!part_equal(&c->cur, lk, p) && part_equal(&c->cur, &c->prev, p) &&
            box_to_rect(c, c->cur.box[p], &r))
            area += (long)(r.x1 - r.x0) * (r.y1 - r.y0);
    }
    return area;
}

/* the usable slot with the least dirty area (its rectangles in c->rect), or -1 */
static int best_slot(cpdr_layer *c, const cpdr_batch *b)
{
    int best = -1;
    long best_area = (long)(CPDR_LAYER_MAX_DIRTY * c->w * c->h);
    for (int i = 0; i < CPDR_LAYER_SLOTS; i++) {
        if (!c->slot[i].valid)
            continue;
        cpdr_layer_rect r[CPDR_LAYER_RECTS_MAX];
        long area;
        const int n = dirty_rects(c, b, &c->slot[i].key, r, &area);
        if (n >= 0 && area <= best_area) {
            best = i;
            best_area = area;
            c->nrect = n;
            memcpy(c->rect, r, (size_t)n * sizeof *r);
        }
    }
    return best;
}

cpd_status cpdr_layer_plan(cpdr_layer *c, const cpdr_batch *b, cpdr_layer_mode *mode, int *slot)
{
    *mode = CPDR_LAYER_WHOLE;
    *slot = -1;
    c->plans++;
    /* the previous frame's lists become prev, this frame's are made in cur */
    const cpdr_layer_key t = c->prev;
    c->prev = c->cur;
    c->cur = t;
    const int had_prev = c->prev_valid;
    c->prev_valid = 0;
    const int ok = static_lists(c, b);
    if (!ok)
        return oom();
    if (ok < 0 || b->overflow) {
        c->whole++;
        return cpd_ok();
    }
    c->prev_valid = 1;
    int s = best_slot(c, b);
    cpdr_layer_mode m = CPDR_LAYER_HIT;
    const int exact = s >= 0 && key_equal(&c->slot[s].key, &c->cur);
    if (!exact && had_prev &&
        (s < 0 || stable_stale_area(c, &c->slot[s].key) >= CPDR_LAYER_REBUILD * c->w * c->h)) {
        /* a second frame and no layer for it, or enough of the closest layer stale and
         * settled: draw one, into an empty slot, else over the least recently used (the
         * other heater state, say, comes back to the slot that has it) */
        const int v = victim_slot(c);
        c->slot[v].valid = 0;
        if (!key_copy(&c->slot[v].key, &c->cur))
            return oom();
        if (!c->slot[v].px && !(c->slot[v].px = malloc((size_t)c->w * c->h * 4)))
            return oom();
        long area;
        cpdr_layer_rect r[CPDR_LAYER_RECTS_MAX];
        const int n = dirty_rects(c, b, NULL, r, &area);
        if (n >= 0 && area <= CPDR_LAYER_MAX_DIRTY * c->w * c->h) {
            c->slot[v].valid = 1;
            c->nrect = n;
            memcpy(c->rect, r, (size_t)n * sizeof *r);
            s = v;
            m = CPDR_LAYER_BUILD;
        } else if (v == s)
            s = -1; /* else s keeps its own rectangles (best_slot) */
    }
    if (s < 0) {
        c->whole++;
        return cpd_ok();
    }
    if (!fill_rects(c, b))
        return oom();
    if (c->nsub_flat > b->flat_cap || c->nsub_text > b->text_cap) { /* the GL buffers' sizes */
        if (m == CPDR_LAYER_BUILD)
            c->slot[s].valid = 0;
        c->whole++;
        return cpd_ok();
    }
    c->slot[s].used = c->plans;
    *mode = m;
    *slot = s;
    if (m == CPDR_LAYER_BUILD)
        c->builds++;
    else
        c->hits++;
    c->stale += m == CPDR_LAYER_HIT && !exact;
    return cpd_ok();
}
