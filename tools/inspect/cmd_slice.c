/*
 * cmd_slice.c - `flock-inspect slice FILE --z3 .. --z4 .. --z5 .. --z6 ..`:
 * a picture (PNG) or a terminal view (--ascii) of one (z1, z2) plane.
 *
 * The PNG colours each pixel with the table's action at the grid point that
 * the pixel's centre quantizes to (the runtime's per-axis rounding core,
 * flock_axis_round()), so what is drawn is what a follower at that spot
 * would do. z1 points right (the leader's heading), z2 up (its left side).
 */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "canvas.h"
#include "inspect.h"
#include "json.h"

/* Colours of the actions -1, 0, +1 (Paul Tol's "bright" blue, light grey, red). */
static const rgb_t action_rgb[3] = {FLOCK_RGB(0x44, 0x77, 0xAA), FLOCK_RGB(0xDD, 0xDD, 0xDD),
                                          FLOCK_RGB(0xEE, 0x66, 0x77)};
#define RGB_BLACK FLOCK_RGB(0, 0, 0)
#define RGB_WHITE FLOCK_RGB(255, 255, 255)
#define RGB_FRAME FLOCK_RGB(0x44, 0x44, 0x44)
#define RGB_TEXT FLOCK_RGB(0x11, 0x11, 0x11)
#define RGB_SLOT FLOCK_RGB(0x22, 0x88, 0x33) /* Paul Tol's "bright" green, apart from the actions' colours */

#define MARGIN_LEFT 80
#define MARGIN_TOP 84
#define MARGIN_BOTTOM 64
#define MARGIN_RIGHT 330
#define XTITLE "z1 (m): ahead of the leader ->"

static void usage(FILE *out)
{
    fputs("usage: flock-inspect slice [--z3 DEG] [--z4 DEG] [--z5 DEG] [--z6 DEG]\n"
          "                           (-o SLICE.png [--size PX] [--json] | --ascii [--stride N]) FILE\n"
          "\n"
          "Draws the (z1, z2) plane of the table at the grid values nearest to the given\n"
          "z3..z6: one colour per action (-1: roll command one step left, blue; 0: hold,\n"
          "grey; +1: one step right, red) with a legend, the annulus a..b, the table's\n"
          "slot where it has one (its radial edges and arcs, green), the leader at the\n"
          "origin pointing along z1 (to the right; z2, the leader's left, is up) and\n"
          "axes in metres.\n"
          "\n"
          "  --z3 DEG         heading difference psi_f - psi_l, degrees (default 0)\n"
          "  --z4 DEG         follower roll, degrees (default 0)\n"
          "  --z5 DEG         leader roll, degrees (default 0)\n"
          "  --z6 DEG         leader roll command, degrees (default 0)\n"
          "  -o, --output F   write a PNG picture to F\n"
          "  --size PX        pixels along the longer side of the plot (default 640, 64..8192)\n"
          "  --json           with -o: print the picture's layout and the action counts as JSON\n"
          "  --ascii          print the slice as text instead (one character per grid cell;\n"
          "                   '-' left, '.' hold, '+' right; '=' ':' '#' the same inside the\n"
          "                   annulus, or in the slot where the table has one; 'L' the\n"
          "                   leader's cell)\n"
          "  --stride N       with --ascii: show every N-th cell on each axis (default 1)\n"
          "  -h, --help       show this help\n"
          "\n"
          "Example: flock-inspect slice --z3 30 --z6 10 -o slice.png policy.flkt\n"
          "\n"
          "Exit status: 0 ok, 2 usage error, 3 unreadable or corrupt file, or the picture\n"
          "cannot be written.\n",
          out);
}

typedef struct slice_view {
    const flock_table_t *t;
    const char *path;
    uint32_t slice;
    uint32_t idx[FLOCK_DIMS];
    uint32_t clamped_mask;
    double requested[FLOCK_DIMS]; /* human units */
    int8_t *actions;              /* n1 * n2 */
    uint32_t counts[3];
} slice_view_t;

static double nice_step(double extent, int max_ticks)
{
    static const double mult[3] = {1.0, 2.0, 5.0};
    double p = pow(10.0, floor(log10(extent / max_ticks)));
    int k;
    for (;;) {
        for (k = 0; k < 3; k++) {
            if (extent / (mult[k] * p) <= max_ticks) {
                return mult[k] * p;
            }
        }
        p *= 10.0;
    }
}

/*
 * Ticks at multiples of tick within [lo, hi]: returns how many (0 when there would be more than
 * max_ticks, or the values are not finite) and the first in *first. Counting in integers keeps
 * the loops finite even where tick is below the resolution of the values (odd fuzzed grids).
 */
static long tick_count(double lo, double hi, double tick, long max_ticks, double *first)
{
    double k0, k1;
    if (!(tick > 0.0) || !isfinite(lo) || !isfinite(hi) || !isfinite(tick)) return 0;
    k0 = ceil(lo / tick);
    k1 = floor((hi + 1e-9) / tick);
    if (!isfinite(k0) || !isfinite(k1) || k1 < k0 || k1 - k0 >= (double)max_ticks) return 0;
    *first = k0;
    return (long)(k1 - k0) + 1;
}

static void human(const slice_view_t *v, int axis, char *buf, size_t size)
{
    inspect_format_value(buf, size, inspect_axis_to_human(axis, inspect_axis_value(&v->t->grid, axis, v->idx[axis])));
}

static void action_label(const slice_view_t *v, int a, char *buf, size_t size)
{
    double cmd;
    char c[32];
    static const char *const what[3] = {"left", "hold", "right"};
    if (inspect_action_command(&v->t->grid, v->idx[FLOCK_Z4], a, &cmd) != 0) {
        snprintf(buf, size, "%2s %s: not available", inspect_action_str(a), what[a + 1]);
        return;
    }
    inspect_format_value(c, sizeof c, inspect_axis_to_human(FLOCK_Z4, cmd));
    snprintf(buf, size, "%2s %-5s cmd %s deg", inspect_action_str(a), what[a + 1], c);
}

typedef struct plot_geom {
    int left, top, w, h;
    double ppm;               /* pixels per metre */
    double z1_min, z1_max, z2_min, z2_max; /* metres, plot edges */
} plot_geom_t;

static double px_of_z1(const plot_geom_t *g, double z1) { return g->left + (z1 - g->z1_min) * g->ppm; }
static double py_of_z2(const plot_geom_t *g, double z2) { return g->top + (g->z2_max - z2) * g->ppm; }

/* What the picture holds around the plot: titles, the legend's column, the image size. */
typedef struct plot_frame {
    char title[256], subtitle[1024];
    int legend_x, width, height;
} plot_frame_t;

/* Plot geometry (square metres at size_px over the longer extent) and the frame around it. */
static void plot_layout(const slice_view_t *v, int size_px, plot_geom_t *g, plot_frame_t *f)
{
    const flock_table_t *t = v->t;
    const flock_axis_t *a1 = &t->grid.axis[FLOCK_Z1], *a2 = &t->grid.axis[FLOCK_Z2];
    const double e1 = (double)a1->count * (double)a1->step, e2 = (double)a2->count * (double)a2->step;
    char v3[32], v4[32], v5[32], v6[32];

    g->ppm = (double)size_px / (e1 > e2 ? e1 : e2);
    g->w = (int)lround(e1 * g->ppm);
    g->h = (int)lround(e2 * g->ppm);
    if (g->w < 1) g->w = 1;
    if (g->h < 1) g->h = 1;
    g->left = MARGIN_LEFT;
    g->top = MARGIN_TOP;
    g->z1_min = (double)a1->first - 0.5 * (double)a1->step;
    g->z1_max = g->z1_min + g->w / g->ppm;
    g->z2_max = inspect_axis_value(&t->grid, FLOCK_Z2, a2->count - 1u) + 0.5 * (double)a2->step;
    g->z2_min = g->z2_max - g->h / g->ppm;
    human(v, FLOCK_Z3, v3, sizeof v3);
    human(v, FLOCK_Z4, v4, sizeof v4);
    human(v, FLOCK_Z5, v5, sizeof v5);
    human(v, FLOCK_Z6, v6, sizeof v6);
    snprintf(f->title, sizeof f->title, "z3 = %s deg  z4 = %s deg  z5 = %s deg  z6 = %s deg", v3, v4, v5, v6);
    snprintf(f->subtitle, sizeof f->subtitle,
             "%s   slice %lu of %lu   K = %lu  Np = %lu  seed %llu  config 0x%016llx",
             v->path, (unsigned long)v->slice, (unsigned long)t->slice_count, (unsigned long)t->horizon_k,
             (unsigned long)t->samples_np, (unsigned long long)t->seed, (unsigned long long)t->config_hash);
    /* The legend goes right of the plot and of the z1 axis title, whichever is wider. */
    f->legend_x = g->left + (g->w > canvas_text_width(XTITLE, 2) ? g->w : canvas_text_width(XTITLE, 2)) + 24;
    f->width = f->legend_x + MARGIN_RIGHT;
    if (f->width < 16 + canvas_text_width(f->title, 2)) f->width = 16 + canvas_text_width(f->title, 2);
    if (f->width < 16 + canvas_text_width(f->subtitle, 1)) f->width = 16 + canvas_text_width(f->subtitle, 1);
    f->height = MARGIN_TOP + g->h + MARGIN_BOTTOM;
    if (f->height < MARGIN_TOP + 300) f->height = MARGIN_TOP + 300; /* room for the legend */
    if (flock_cost_has_slot(&t->cost) && f->height < MARGIN_TOP + 330) f->height = MARGIN_TOP + 330;
}

/* Cells: every pixel gets the action of the grid point its centre quantizes to. */
static void draw_cells(canvas_t *c, const slice_view_t *v, const plot_geom_t *g)
{
    const flock_axis_t *a1 = &v->t->grid.axis[FLOCK_Z1], *a2 = &v->t->grid.axis[FLOCK_Z2];
    int px, py;
    for (py = 0; py < g->h; py++) {
        const float z2 = (float)(g->z2_max - (py + 0.5) / g->ppm);
        uint32_t cl = 0;
        const uint32_t i2 = flock_axis_round((z2 - a2->first) / a2->step, a2->count, a2->wraps, &cl);
        for (px = 0; px < g->w; px++) {
            const float z1 = (float)(g->z1_min + (px + 0.5) / g->ppm);
            const uint32_t i1 = flock_axis_round((z1 - a1->first) / a1->step, a1->count, a1->wraps, &cl);
            const int act = v->actions[i1 + a1->count * i2];
            canvas_set(c, g->left + px, g->top + py, action_rgb[act + 1]);
        }
    }
}

/*
 * The slot (docs/model.md, "The cost"): its radial edges at bearing +- width / 2
 * and its arcs at a and b, in the leader's frame (bearing counter-clockwise from
 * +z1, so +90 deg is up). Arcs as short straight pieces, one per degree or less.
 */
static void draw_slot(canvas_t *c, const flock_table_t *t, const plot_geom_t *g)
{
    const double th = (double)t->cost.slot_bearing_rad, w = (double)t->cost.slot_width_rad;
    const double a = (double)t->cost.a_m, b = (double)t->cost.b_m;
    const int n = 8 + (int)ceil(w * HOST_RAD_TO_DEG);
    int k, e;
    if (!flock_cost_has_slot(&t->cost)) return;
    for (e = -1; e <= 1; e += 2) {
        const double phi = th + 0.5 * e * w;
        canvas_line(c, px_of_z1(g, a * cos(phi)), py_of_z2(g, a * sin(phi)), px_of_z1(g, b * cos(phi)),
                    py_of_z2(g, b * sin(phi)), 3.0, RGB_SLOT);
    }
    for (k = 0; k < n; k++) {
        const double p0 = th - 0.5 * w + w * k / n, p1 = th - 0.5 * w + w * (k + 1) / n;
        canvas_line(c, px_of_z1(g, a * cos(p0)), py_of_z2(g, a * sin(p0)), px_of_z1(g, a * cos(p1)),
                    py_of_z2(g, a * sin(p1)), 3.0, RGB_SLOT);
        canvas_line(c, px_of_z1(g, b * cos(p0)), py_of_z2(g, b * sin(p0)), px_of_z1(g, b * cos(p1)),
                    py_of_z2(g, b * sin(p1)), 3.0, RGB_SLOT);
    }
}

/* The annulus a..b, the slot and the leader at the origin, clipped to the plot, and the plot's frame. */
static void draw_leader(canvas_t *c, const flock_table_t *t, const plot_geom_t *g, const plot_frame_t *f)
{
    const double ox = px_of_z1(g, 0.0), oy = py_of_z2(g, 0.0);
    canvas_circle(c, ox, oy, (double)t->cost.a_m * g->ppm, 2.0, 0.0, RGB_BLACK);
    canvas_circle(c, ox, oy, (double)t->cost.b_m * g->ppm, 2.0, 6.0, RGB_BLACK);
    draw_slot(c, t, g);

    /* Leader: a triangle at the origin pointing along +z1 (to the right). */
    canvas_triangle(c, ox + 15, oy, ox - 10, oy - 10, ox - 10, oy + 10, RGB_WHITE);
    canvas_triangle(c, ox + 12, oy, ox - 8, oy - 7, ox - 8, oy + 7, RGB_BLACK);

    /* Clip anything drawn outside the plot (circles of large radii). */
    canvas_fill(c, 0, 0, f->width, g->top, RGB_WHITE);
    canvas_fill(c, 0, g->top + g->h, f->width, f->height - g->top - g->h, RGB_WHITE);
    canvas_fill(c, 0, g->top, g->left, g->h, RGB_WHITE);
    canvas_fill(c, g->left + g->w, g->top, f->width - g->left - g->w, g->h, RGB_WHITE);
    canvas_rect(c, g->left - 1, g->top - 1, g->w + 2, g->h + 2, RGB_FRAME);
}

/* Axes: ticks and labels in metres, the same round spacing on both (metres look alike). */
static void draw_axes(canvas_t *c, const plot_geom_t *g)
{
    /* The smallest round spacing (1, 2, 5 x 10^k m) at least 60 pixels apart. */
    const double tick = nice_step(60.0 / g->ppm, 1);
    char text[64];
    double k0 = 0.0;
    long nt, kt;

    nt = tick_count(g->z1_min, g->z1_max, tick, 1000, &k0);
    for (kt = 0; kt < nt; ++kt) {
        const double z = (k0 + (double)kt) * tick;
        const int x = (int)lround(px_of_z1(g, z));
        canvas_fill(c, x, g->top + g->h + 1, 1, 6, RGB_FRAME);
        inspect_format_value(text, sizeof text, z);
        canvas_text(c, x - canvas_text_width(text, 2) / 2, g->top + g->h + 10, text, 2, RGB_TEXT);
    }
    nt = tick_count(g->z2_min, g->z2_max, tick, 1000, &k0);
    for (kt = 0; kt < nt; ++kt) {
        const double z = (k0 + (double)kt) * tick;
        const int yy = (int)lround(py_of_z2(g, z));
        canvas_fill(c, g->left - 7, yy, 6, 1, RGB_FRAME);
        inspect_format_value(text, sizeof text, z);
        canvas_text(c, g->left - 10 - canvas_text_width(text, 2), yy - 7, text, 2, RGB_TEXT);
    }
    canvas_text(c, g->left, g->top + g->h + 34, XTITLE, 2, RGB_TEXT);
    canvas_text(c, 8, g->top - 22, "z2 (m): left of the leader", 2, RGB_TEXT);
}

/* Legend: the three actions with their share of the slice, the annulus, the leader. */
static void draw_legend(canvas_t *c, const slice_view_t *v, const plot_geom_t *g, int legend_x)
{
    const flock_table_t *t = v->t;
    char text[256];
    int k, y = g->top;

    canvas_text(c, legend_x, y, "action", 2, RGB_TEXT);
    y += 24;
    for (k = 0; k < 3; k++) {
        const double share = 100.0 * v->counts[k] / (double)t->slice_states;
        canvas_fill(c, legend_x, y, 22, 16, action_rgb[k]);
        canvas_rect(c, legend_x, y, 22, 16, RGB_FRAME);
        action_label(v, k - 1, text, sizeof text);
        canvas_text(c, legend_x + 30, y + 1, text, 2, RGB_TEXT);
        snprintf(text, sizeof text, "%.1f%% of the slice", share);
        canvas_text(c, legend_x + 30, y + 21, text, 2, FLOCK_RGB(0x55, 0x55, 0x55));
        y += 46;
    }
    y += 10;
    canvas_line(c, legend_x, y + 7, legend_x + 22, y + 7, 2.0, RGB_BLACK);
    snprintf(text, sizeof text, "a = %g m", (double)t->cost.a_m);
    canvas_text(c, legend_x + 30, y, text, 2, RGB_TEXT);
    y += 24;
    for (k = 0; k < 22; k += 12) {
        canvas_line(c, legend_x + k, y + 7, legend_x + k + 6, y + 7, 2.0, RGB_BLACK);
    }
    snprintf(text, sizeof text, "b = %g m (annulus)", (double)t->cost.b_m);
    canvas_text(c, legend_x + 30, y, text, 2, RGB_TEXT);
    y += 28;
    canvas_triangle(c, legend_x + 20, y + 7, legend_x + 2, y, legend_x + 2, y + 14, RGB_BLACK);
    canvas_text(c, legend_x + 30, y, "leader, heading +z1", 2, RGB_TEXT);
    y += 28;
    if (flock_cost_has_slot(&t->cost)) {
        char b[32], w[32];
        canvas_line(c, legend_x, y + 7, legend_x + 22, y + 7, 3.0, RGB_SLOT);
        inspect_format_value(b, sizeof b, (double)t->cost.slot_bearing_rad * HOST_RAD_TO_DEG);
        inspect_format_value(w, sizeof w, (double)t->cost.slot_width_rad * HOST_RAD_TO_DEG);
        snprintf(text, sizeof text, "slot %s deg, %s wide", b, w);
        canvas_text(c, legend_x + 30, y, text, 2, RGB_TEXT);
        y += 28;
    }
    if (v->clamped_mask != 0) {
        canvas_text(c, legend_x, y, "note: requested values were", 1, RGB_TEXT);
        canvas_text(c, legend_x, y + 10, "outside the grid (clamped)", 1, RGB_TEXT);
    }
}

static int draw_png(const slice_view_t *v, const char *out_path, int size_px, plot_geom_t *g, int *img_w,
                    int *img_h)
{
    plot_frame_t f;
    canvas_t c;
    char err[512];

    plot_layout(v, size_px, g, &f);
    *img_w = f.width;
    *img_h = f.height;
    if (canvas_init(&c, f.width, f.height, RGB_WHITE) != 0) {
        inspect_error("slice", "cannot allocate a %d x %d picture", f.width, f.height);
        return HOST_EXIT_FAILURE;
    }
    draw_cells(&c, v, g);
    draw_leader(&c, v->t, g, &f);
    draw_axes(&c, g);
    canvas_text(&c, 8, 8, f.title, 2, RGB_TEXT);
    canvas_text(&c, 8, 32, f.subtitle, 1, FLOCK_RGB(0x55, 0x55, 0x55));
    draw_legend(&c, v, g, f.legend_x);

    if (canvas_write_png(&c, out_path, err, sizeof err) != 0) {
        inspect_error("slice", "%s", err);
        canvas_free(&c);
        return HOST_EXIT_IO;
    }
    canvas_free(&c);
    return HOST_EXIT_OK;
}

static void print_ascii(const slice_view_t *v, uint32_t stride)
{
    const flock_table_t *t = v->t;
    const flock_axis_t *a1 = &t->grid.axis[FLOCK_Z1], *a2 = &t->grid.axis[FLOCK_Z2];
    const uint32_t n1 = a1->count, n2 = a2->count;
    static const char plain[3] = {'-', '.', '+'}, ring[3] = {'=', ':', '#'};
    char v3[32], v4[32], v5[32], v6[32], lab[3][64], buf[32], buf_slot[160];
    const int slot = flock_cost_has_slot(&t->cost);
    uint32_t i1, i2, o1 = UINT32_MAX, o2 = UINT32_MAX, cl = 0;
    uint32_t ncols = (n1 + stride - 1) / stride, col;
    char *line = malloc(ncols + 1), *labels = malloc(ncols + 16);
    double tick;
    long r;
    int k;

    if (line == NULL || labels == NULL) {
        free(line);
        free(labels);
        return;
    }
    /* The leader's cell, if the origin lies on the grid. */
    if (0.0 >= a1->first - 0.5 * a1->step && 0.0 <= inspect_axis_value(&t->grid, 0, n1 - 1) + 0.5 * a1->step &&
        0.0 >= a2->first - 0.5 * a2->step && 0.0 <= inspect_axis_value(&t->grid, 1, n2 - 1) + 0.5 * a2->step) {
        o1 = flock_axis_round((0.0f - a1->first) / a1->step, n1, a1->wraps, &cl);
        o2 = flock_axis_round((0.0f - a2->first) / a2->step, n2, a2->wraps, &cl);
    }
    human(v, FLOCK_Z3, v3, sizeof v3);
    human(v, FLOCK_Z4, v4, sizeof v4);
    human(v, FLOCK_Z5, v5, sizeof v5);
    human(v, FLOCK_Z6, v6, sizeof v6);
    for (k = 0; k < 3; k++) {
        action_label(v, k - 1, lab[k], sizeof lab[k]);
    }
    printf("%s: slice %lu, z3 = %s deg, z4 = %s deg, z5 = %s deg, z6 = %s deg%s\n", v->path,
           (unsigned long)v->slice, v3, v4, v5, v6, v->clamped_mask ? " (requested values clamped)" : "");
    printf("z1 (m, ahead of the leader) to the right, z2 (m, left of the leader) up; every %lu. cell\n",
           (unsigned long)stride);
    printf("'-' %s   '.' %s   '+' %s\n", lab[0], lab[1], lab[2]);
    if (slot) {
        inspect_slot_text(&t->cost, buf_slot, sizeof buf_slot);
        printf("'=' ':' '#' the same inside the slot, %s;  'L' the leader (heading +z1)\n", buf_slot);
    } else {
        printf("'=' ':' '#' the same inside the annulus a = %g m .. b = %g m;  'L' the leader (heading +z1)\n",
               (double)t->cost.a_m, (double)t->cost.b_m);
    }
    for (r = (long)((n2 - 1) / stride) * (long)stride; r >= 0; r -= (long)stride) {
        i2 = (uint32_t)r;
        for (i1 = 0, col = 0; i1 < n1; i1 += stride, col++) {
            const double z1 = inspect_axis_value(&t->grid, 0, i1), z2 = inspect_axis_value(&t->grid, 1, i2);
            const double rho = sqrt(z1 * z1 + z2 * z2);
            const int act = v->actions[i1 + n1 * i2];
            int in_ring = rho >= (double)t->cost.a_m && rho <= (double)t->cost.b_m;
            if (slot) { /* in the slot: its distance 0, to float rounding on the edges */
                float d = 1.0f;
                in_ring = flock_slot_distance(&t->cost, (float)z1, (float)z2, &d) == FLOCK_OK && d <= 1e-3f;
            }
            if (o1 != UINT32_MAX && i1 <= o1 && o1 < i1 + stride && i2 <= o2 && o2 < i2 + stride) {
                line[col] = 'L';
            } else {
                line[col] = in_ring ? ring[act + 1] : plain[act + 1];
            }
        }
        line[col] = '\0';
        inspect_format_value(buf, sizeof buf, inspect_axis_value(&t->grid, 1, i2));
        printf("%7s |%s\n", buf, line);
    }
    /* x axis: a ruler with ticks and labels at round metre values. */
    memset(line, '-', ncols);
    line[ncols] = '\0';
    memset(labels, ' ', ncols + 15);
    labels[ncols + 15] = '\0';
    tick = nice_step((double)n1 * a1->step, (int)(ncols / 8 > 1 ? ncols / 8 : 1));
    {
        long last_end = -2;
        double k0 = 0.0;
        const long nt = tick_count(a1->first, inspect_axis_value(&t->grid, 0, n1 - 1), tick, 1000, &k0);
        long kt;
        for (kt = 0; kt < nt; ++kt) {
            const double z = (k0 + (double)kt) * tick;
            const long cell = lround((z - a1->first) / a1->step);
            const long c0 = cell / (long)stride;
            size_t len;
            long start;
            if (c0 < 0 || c0 >= (long)ncols) continue;
            line[c0] = '+';
            inspect_format_value(buf, sizeof buf, z);
            len = strlen(buf);
            start = c0 - (long)len / 2;
            if (start < 0) start = 0;
            if (start <= last_end + 1 || start + (long)len > (long)ncols + 15) continue;
            memcpy(labels + start, buf, len);
            last_end = start + (long)len - 1;
        }
    }
    {
        long end = (long)ncols + 14;
        while (end >= 0 && labels[end] == ' ') labels[end--] = '\0';
    }
    printf("%7s +%s\n", "", line);
    printf("%7s  %s\n", "", labels);
    printf("%7s  z1 (m)\n", "");
    free(line);
    free(labels);
}

static void print_json(const slice_view_t *v, const char *out_path, int w, int h, const plot_geom_t *g)
{
    json_t j;
    char hex[16];
    int i, k;
    json_init(&j, stdout);
    json_object_begin(&j, NULL);
    json_object_begin(&j, "image");
    json_string(&j, "path", out_path);
    json_int(&j, "width_px", w);
    json_int(&j, "height_px", h);
    json_object_end(&j);
    json_object_begin(&j, "plot");
    json_int(&j, "left_px", g->left);
    json_int(&j, "top_px", g->top);
    json_int(&j, "width_px", g->w);
    json_int(&j, "height_px", g->h);
    json_number(&j, "px_per_m", g->ppm);
    json_number(&j, "z1_min_m", g->z1_min);
    json_number(&j, "z1_max_m", g->z1_max);
    json_number(&j, "z2_min_m", g->z2_min);
    json_number(&j, "z2_max_m", g->z2_max);
    json_object_end(&j);
    json_object_begin(&j, "colors");
    for (k = 0; k < 3; k++) {
        char key[4];
        snprintf(key, sizeof key, "%+d", k - 1);
        snprintf(hex, sizeof hex, "#%06lx", (unsigned long)action_rgb[k]);
        json_string(&j, k == 1 ? "0" : key, hex);
    }
    json_object_end(&j);
    json_object_begin(&j, "slice");
    json_uint(&j, "index", v->slice);
    for (i = FLOCK_Z3; i < FLOCK_DIMS; i++) {
        char key[16];
        snprintf(key, sizeof key, "%s_deg", inspect_axis_name(i));
        json_number(&j, key, inspect_axis_to_human(i, inspect_axis_value(&v->t->grid, i, v->idx[i])));
    }
    json_array_begin(&j, "index_z3_z6");
    for (i = FLOCK_Z3; i < FLOCK_DIMS; i++) {
        json_uint(&j, NULL, v->idx[i]);
    }
    json_array_end(&j);
    json_bool(&j, "clamped", v->clamped_mask != 0);
    json_object_end(&j);
    if (flock_cost_has_slot(&v->t->cost)) { /* only where there is one: other tables print as before */
        json_object_begin(&j, "slot");
        json_number(&j, "bearing_deg", inspect_axis_to_human(FLOCK_Z3, (double)v->t->cost.slot_bearing_rad));
        json_number(&j, "width_deg", inspect_axis_to_human(FLOCK_Z3, (double)v->t->cost.slot_width_rad));
        snprintf(hex, sizeof hex, "#%06lx", (unsigned long)RGB_SLOT);
        json_string(&j, "color", hex);
        json_object_end(&j);
    }
    json_object_begin(&j, "counts");
    json_uint(&j, "-1", v->counts[0]);
    json_uint(&j, "0", v->counts[1]);
    json_uint(&j, "+1", v->counts[2]);
    json_object_end(&j);
    json_object_end(&j);
    json_finish(&j);
}

int cmd_slice(int argc, char **argv)
{
    static const struct option opts[] = {
        {"z3", required_argument, NULL, '3'},   {"z4", required_argument, NULL, '4'},
        {"z5", required_argument, NULL, '5'},   {"z6", required_argument, NULL, '6'},
        {"output", required_argument, NULL, 'o'}, {"size", required_argument, NULL, 's'},
        {"ascii", no_argument, NULL, 'a'},      {"stride", required_argument, NULL, 't'},
        {"json", no_argument, NULL, 'j'},       {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    double zh[FLOCK_DIMS] = {0, 0, 0, 0, 0, 0}, zsi[FLOCK_DIMS];
    const char *out_path = NULL;
    unsigned long size_px = 640, stride = 1;
    int ascii = 0, json = 0, c, rc, st, i, w = 0, h = 0;
    inspect_file_t f;
    slice_view_t v;
    plot_geom_t g;
    uint32_t k;

    optind = 0;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1) {
        switch (c) {
        case '3': case '4': case '5': case '6':
            if (inspect_parse_double(optarg, &zh[c - '1']) != 0) {
                inspect_error("slice", "--z%c needs a number of degrees, not '%s'", c, optarg);
                return HOST_EXIT_USAGE;
            }
            break;
        case 'o': out_path = optarg; break;
        case 's':
            if (inspect_parse_uint(optarg, 64, 8192, &size_px) != 0) {
                inspect_error("slice", "--size needs a number of pixels in 64..8192, not '%s'", optarg);
                return HOST_EXIT_USAGE;
            }
            break;
        case 'a': ascii = 1; break;
        case 't':
            if (inspect_parse_uint(optarg, 1, 65536, &stride) != 0) {
                inspect_error("slice", "--stride needs a whole number >= 1, not '%s'", optarg);
                return HOST_EXIT_USAGE;
            }
            break;
        case 'j': json = 1; break;
        case 'h': usage(stdout); return HOST_EXIT_OK;
        default: return inspect_bad_option("slice", c, argv);
        }
    }
    if (argc - optind != 1) {
        inspect_error("slice", "expected one FILE (see 'flock-inspect slice --help')");
        return HOST_EXIT_USAGE;
    }
    if (out_path == NULL && !ascii) {
        inspect_error("slice", "say where the picture goes (-o SLICE.png) or use --ascii");
        return HOST_EXIT_USAGE;
    }
    if (ascii && json) {
        inspect_error("slice", "--json describes the PNG; it does not go with --ascii");
        return HOST_EXIT_USAGE;
    }
    rc = inspect_load(&f, argv[optind]);
    if (rc != HOST_EXIT_OK) {
        return rc;
    }
    memset(&v, 0, sizeof v);
    v.t = &f.table;
    v.path = f.path;
    for (i = 0; i < FLOCK_DIMS; i++) {
        v.requested[i] = zh[i];
        zsi[i] = inspect_axis_from_human(i, zh[i]);
    }
    st = inspect_slice_select(&f.table.grid, zsi, v.idx, &v.slice, &v.clamped_mask);
    if (st < 0) {
        inspect_error("slice", "slice values out of range: %s", flock_strerror(st));
        inspect_unload(&f);
        return HOST_EXIT_USAGE;
    }
    v.actions = malloc(f.table.slice_states);
    if (v.actions == NULL || inspect_slice_decode(&f.table, v.slice, v.actions) != FLOCK_OK) {
        inspect_error("slice", "cannot decode slice %lu", (unsigned long)v.slice);
        free(v.actions);
        inspect_unload(&f);
        return HOST_EXIT_BAD_INPUT;
    }
    for (k = 0; k < f.table.slice_states; k++) {
        v.counts[v.actions[k] + 1]++;
    }
    if (v.clamped_mask != 0) {
        inspect_error("slice", "note: some of z3..z6 lie outside the grid; the nearest edge values are shown");
    }
    rc = HOST_EXIT_OK;
    if (ascii) {
        print_ascii(&v, (uint32_t)stride);
    }
    if (out_path != NULL) {
        rc = draw_png(&v, out_path, (int)size_px, &g, &w, &h);
        if (rc == HOST_EXIT_OK && json) {
            print_json(&v, out_path, w, h, &g);
        } else if (rc == HOST_EXIT_OK && !ascii) {
            printf("wrote %s (%d x %d pixels): slice %lu, %lu x -1, %lu x 0, %lu x +1\n", out_path, w, h,
                   (unsigned long)v.slice, (unsigned long)v.counts[0], (unsigned long)v.counts[1],
                   (unsigned long)v.counts[2]);
        }
    }
    free(v.actions);
    inspect_unload(&f);
    return rc;
}
