/*
 * canvas.h - an RGB raster with the few drawing primitives flock-inspect's
 * pictures need (filled rectangles, lines, circles, triangles, text in the
 * built-in 5x7 font) and a PNG writer (libpng).
 *
 * Coordinates are pixels, x to the right, y down, (0, 0) the top-left
 * corner. Drawing outside the canvas is clipped, never an error.
 *
 * Example:
 *   flock_canvas_t c;
 *   if (flock_canvas_init(&c, 640, 480, FLOCK_RGB(255, 255, 255)) == 0) {
 *       flock_canvas_text(&c, 10, 10, "hello", 2, FLOCK_RGB(0, 0, 0));
 *       flock_canvas_write_png(&c, "out.png", errbuf, sizeof errbuf);
 *       flock_canvas_free(&c);
 *   }
 */
#ifndef FLOCK_INSPECT_CANVAS_H
#define FLOCK_INSPECT_CANVAS_H

#include <stddef.h>
#include <stdint.h>

/* A colour as 0xRRGGBB. */
typedef uint32_t flock_rgb_t;
#define FLOCK_RGB(r, g, b) ((flock_rgb_t)(((uint32_t)(r) << 16) | ((uint32_t)(g) << 8) | (uint32_t)(b)))

/* Largest canvas side accepted, pixels. */
#define FLOCK_CANVAS_MAX_SIDE 16384

typedef struct flock_canvas {
    int width;     /* pixels */
    int height;    /* pixels */
    uint8_t *rgb;  /* width * height * 3 bytes, row-major, owned */
} flock_canvas_t;

/* Allocates a width x height canvas filled with bg. Returns 0, or -1 (bad size, out of memory). */
int flock_canvas_init(flock_canvas_t *c, int width, int height, flock_rgb_t bg);
void flock_canvas_free(flock_canvas_t *c);

void flock_canvas_set(flock_canvas_t *c, int x, int y, flock_rgb_t colour);
flock_rgb_t flock_canvas_get(const flock_canvas_t *c, int x, int y);
/* Filled rectangle [x, x + w) x [y, y + h). */
void flock_canvas_fill(flock_canvas_t *c, int x, int y, int w, int h, flock_rgb_t colour);
/* Rectangle outline, one pixel wide. */
void flock_canvas_rect(flock_canvas_t *c, int x, int y, int w, int h, flock_rgb_t colour);
/* Line from (x0, y0) to (x1, y1), width pixels thick (1 or more). */
void flock_canvas_line(flock_canvas_t *c, double x0, double y0, double x1, double y1, double width,
                       flock_rgb_t colour);
/* Circle outline of radius r (pixels) centred at (cx, cy), width pixels thick; dashed when dash_px > 0. */
void flock_canvas_circle(flock_canvas_t *c, double cx, double cy, double r, double width, double dash_px,
                         flock_rgb_t colour);
/* Filled triangle. */
void flock_canvas_triangle(flock_canvas_t *c, double x0, double y0, double x1, double y1, double x2,
                           double y2, flock_rgb_t colour);
/*
 * Text with its top-left corner at (x, y), each font pixel drawn as a
 * scale x scale block. Returns the width drawn in pixels.
 */
int flock_canvas_text(flock_canvas_t *c, int x, int y, const char *text, int scale, flock_rgb_t colour);
/* Width in pixels that flock_canvas_text() would use. */
int flock_canvas_text_width(const char *text, int scale);
/* Height in pixels of one line of text at scale. */
int flock_canvas_text_height(int scale);

/*
 * Writes the canvas as an 8-bit RGB PNG. Returns 0, or -1 with a message in
 * err (err_size bytes) when the file cannot be written.
 */
int flock_canvas_write_png(const flock_canvas_t *c, const char *path, char *err, size_t err_size);

#endif /* FLOCK_INSPECT_CANVAS_H */
