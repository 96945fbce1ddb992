/*
 * canvas.c - RGB raster, drawing primitives and PNG output (see canvas.h).
 */
#include "canvas.h"

#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "flock/host/angle.h"
#include "font.h"

int canvas_init(canvas_t *c, int width, int height, rgb_t bg)
{
    size_t n;
    if (c == NULL || width < 1 || height < 1 || width > FLOCK_CANVAS_MAX_SIDE ||
        height > FLOCK_CANVAS_MAX_SIDE) {
        return -1;
    }
    n = (size_t)width * (size_t)height;
    c->rgb = malloc(n * 3u);
    if (c->rgb == NULL) {
        return -1;
    }
    c->width = width;
    c->height = height;
    canvas_fill(c, 0, 0, width, height, bg);
    return 0;
}

void canvas_free(canvas_t *c)
{
    if (c != NULL) {
        free(c->rgb);
        c->rgb = NULL;
        c->width = 0;
        c->height = 0;
    }
}

void canvas_set(canvas_t *c, int x, int y, rgb_t colour)
{
    uint8_t *p;
    if (x < 0 || y < 0 || x >= c->width || y >= c->height) {
        return;
    }
    p = c->rgb + ((size_t)y * (size_t)c->width + (size_t)x) * 3u;
    p[0] = (uint8_t)(colour >> 16);
    p[1] = (uint8_t)(colour >> 8);
    p[2] = (uint8_t)colour;
}

rgb_t canvas_get(const canvas_t *c, int x, int y)
{
    const uint8_t *p;
    if (x < 0 || y < 0 || x >= c->width || y >= c->height) {
        return 0;
    }
    p = c->rgb + ((size_t)y * (size_t)c->width + (size_t)x) * 3u;
    return FLOCK_RGB(p[0], p[1], p[2]);
}

void canvas_fill(canvas_t *c, int x, int y, int w, int h, rgb_t colour)
{
    int x0 = x < 0 ? 0 : x;
    int y0 = y < 0 ? 0 : y;
    int x1 = x + w > c->width ? c->width : x + w;
    int y1 = y + h > c->height ? c->height : y + h;
    int i, j;
    for (j = y0; j < y1; j++) {
        for (i = x0; i < x1; i++) {
            canvas_set(c, i, j, colour);
        }
    }
}

void canvas_rect(canvas_t *c, int x, int y, int w, int h, rgb_t colour)
{
    canvas_fill(c, x, y, w, 1, colour);
    canvas_fill(c, x, y + h - 1, w, 1, colour);
    canvas_fill(c, x, y, 1, h, colour);
    canvas_fill(c, x + w - 1, y, 1, h, colour);
}

/* Clips a pixel box [xa, xb] x [ya, yb] to the canvas. */
static void clip_box(const canvas_t *c, int *xa, int *ya, int *xb, int *yb)
{
    if (*xa < 0) *xa = 0;
    if (*ya < 0) *ya = 0;
    if (*xb >= c->width) *xb = c->width - 1;
    if (*yb >= c->height) *yb = c->height - 1;
}

/* Sets every pixel whose centre lies within width/2 of the segment. */
void canvas_line(canvas_t *c, double x0, double y0, double x1, double y1, double width,
                       rgb_t colour)
{
    const double half = (width < 1.0 ? 1.0 : width) / 2.0;
    const double dx = x1 - x0, dy = y1 - y0;
    const double len2 = dx * dx + dy * dy;
    int xa = (int)floor(fmin(x0, x1) - half), xb = (int)ceil(fmax(x0, x1) + half);
    int ya = (int)floor(fmin(y0, y1) - half), yb = (int)ceil(fmax(y0, y1) + half);
    int i, j;
    clip_box(c, &xa, &ya, &xb, &yb);
    for (j = ya; j <= yb; j++) {
        for (i = xa; i <= xb; i++) {
            const double px = i + 0.5, py = j + 0.5;
            double t = len2 > 0.0 ? ((px - x0) * dx + (py - y0) * dy) / len2 : 0.0;
            double ex, ey;
            if (t < 0.0) t = 0.0;
            if (t > 1.0) t = 1.0;
            ex = px - (x0 + t * dx);
            ey = py - (y0 + t * dy);
            if (ex * ex + ey * ey <= half * half) {
                canvas_set(c, i, j, colour);
            }
        }
    }
}

void canvas_circle(canvas_t *c, double cx, double cy, double r, double width, double dash_px,
                         rgb_t colour)
{
    const double half = (width < 1.0 ? 1.0 : width) / 2.0;
    int xa = (int)floor(cx - r - half), xb = (int)ceil(cx + r + half);
    int ya = (int)floor(cy - r - half), yb = (int)ceil(cy + r + half);
    int i, j;
    clip_box(c, &xa, &ya, &xb, &yb);
    for (j = ya; j <= yb; j++) {
        for (i = xa; i <= xb; i++) {
            const double px = i + 0.5 - cx, py = j + 0.5 - cy;
            const double d = sqrt(px * px + py * py);
            if (fabs(d - r) <= half) {
                if (dash_px > 0.0) {
                    const double arc = (atan2(py, px) + HOST_PI) * r; /* 0 .. 2 pi r */
                    if (fmod(arc, 2.0 * dash_px) >= dash_px) {
                        continue;
                    }
                }
                canvas_set(c, i, j, colour);
            }
        }
    }
}

static double edge(double ax, double ay, double bx, double by, double px, double py)
{
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

void canvas_triangle(canvas_t *c, double x0, double y0, double x1, double y1, double x2,
                           double y2, rgb_t colour)
{
    int xa = (int)floor(fmin(x0, fmin(x1, x2))), xb = (int)ceil(fmax(x0, fmax(x1, x2)));
    int ya = (int)floor(fmin(y0, fmin(y1, y2))), yb = (int)ceil(fmax(y0, fmax(y1, y2)));
    const double area = edge(x0, y0, x1, y1, x2, y2);
    int i, j;
    if (area == 0.0) {
        return;
    }
    clip_box(c, &xa, &ya, &xb, &yb);
    for (j = ya; j <= yb; j++) {
        for (i = xa; i <= xb; i++) {
            const double px = i + 0.5, py = j + 0.5;
            const double w0 = edge(x1, y1, x2, y2, px, py) * area;
            const double w1 = edge(x2, y2, x0, y0, px, py) * area;
            const double w2 = edge(x0, y0, x1, y1, px, py) * area;
            if (w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0) {
                canvas_set(c, i, j, colour);
            }
        }
    }
}

int canvas_text_width(const char *text, int scale)
{
    size_t n = strlen(text);
    if (n == 0) {
        return 0;
    }
    return ((int)n * FLOCK_FONT_ADVANCE - 1) * scale;
}

int canvas_text_height(int scale)
{
    return FLOCK_FONT_H * scale;
}

int canvas_text(canvas_t *c, int x, int y, const char *text, int scale, rgb_t colour)
{
    int k, col, row;
    const int n = (int)strlen(text);
    for (k = 0; k < n; k++) {
        for (row = 0; row < FLOCK_FONT_H; row++) {
            for (col = 0; col < FLOCK_FONT_W; col++) {
                if (font_pixel(text[k], col, row)) {
                    canvas_fill(c, x + (k * FLOCK_FONT_ADVANCE + col) * scale, y + row * scale, scale,
                                      scale, colour);
                }
            }
        }
    }
    return canvas_text_width(text, scale);
}

int canvas_write_png(const canvas_t *c, const char *path, char *err, size_t err_size)
{
    FILE *f;
    png_structp png = NULL;
    png_infop info = NULL;
    volatile int ok = 0;
    int y;

    f = fopen(path, "wb");
    if (f == NULL) {
        snprintf(err, err_size, "cannot create %s: %s", path, strerror(errno));
        return -1;
    }
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    if (png != NULL) {
        info = png_create_info_struct(png);
    }
    if (png == NULL || info == NULL) {
        snprintf(err, err_size, "out of memory while writing %s", path);
    } else if (setjmp(png_jmpbuf(png))) {
        snprintf(err, err_size, "libpng failed while writing %s", path);
    } else {
        png_init_io(png, f);
        png_set_IHDR(png, info, (png_uint_32)c->width, (png_uint_32)c->height, 8, PNG_COLOR_TYPE_RGB,
                     PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
        png_write_info(png, info);
        for (y = 0; y < c->height; y++) {
            png_write_row(png, c->rgb + (size_t)y * (size_t)c->width * 3u);
        }
        png_write_end(png, info);
        ok = 1;
    }
    png_destroy_write_struct(&png, &info);
    if (fclose(f) != 0 && ok) {
        snprintf(err, err_size, "cannot write %s: %s", path, strerror(errno));
        ok = 0;
    }
    if (!ok) {
        struct stat sb;
        if (lstat(path, &sb) == 0 && S_ISREG(sb.st_mode)) {
            remove(path); /* a partial picture, never a device */
        }
        return -1;
    }
    return 0;
}
