/*
 * canvas.h - an RGB raster with the few drawing primitives flock-inspect's
 * pictures need (filled rectangles, lines, circles, triangles, text in the
 * built-in 5x7 font) and a PNG writer (libpng).
 *
 * Coordinates are pixels, x to the right, y down, (0, 0) the top-left
 * corner. Drawing outside the canvas is clipped, never an error.
 *
 * Example:
 *   canvas_t c;
 *   if (canvas_init(&c, 640, 480, FLOCK_RGB(255, 255, 255)) == 0) {
 *       canvas_text(&c, 10, 10, "hello", 2, FLOCK_RGB(0, 0, 0));
 *       canvas_write_png(&c, "out.png", errbuf, sizeof errbuf);
 *       canvas_free(&c);
 *   }
 */
#ifndef FLOCK_INSPECT_CANVAS_H
#define FLOCK_INSPECT_CANVAS_H

#include <stddef.h>
#include <stdint.h>

/* A colour as 0xRRGGBB. */
typedef uint32_t rgb_t;
#define FLOCK_RGB(r, g, b) ((rgb_t)(((uint32_t)(r) << 16) | ((uint32_t)(g) << 8) | (uint32_t)(b)))

/* Largest canvas side accepted, pixels. */
#define FLOCK_CANVAS_MAX_SIDE 16384

typedef struct canvas {
    int width;     /* pixels */
    int height;    /* pixels */
    uint8_t *rgb;  /* width * height * 3 bytes, row-major, owned */
} canvas_t;

/* Allocates a width x height canvas filled with bg. Returns 0, or -1 (bad size, out of memory). */
int canvas_init(canvas_t *c, int width, int height, rgb_t bg);
void canvas_free(canvas_t *c);

void canvas_set(canvas_t *c, int x, int y, rgb_t colour);
rgb_t canvas_get(const canvas_t *c, int x, int y);
/* Filled rectangle [x, x + w) x [y, y + h). */
void canvas_fill(canvas_t *c, int x, int y, int w, int h, rgb_t colour);
/* Rectangle outline, one pixel wide. */
void canvas_rect(canvas_t *c, int x, int y, int w, int h, rgb_t colour);
/* Line from (x0, y0) to (x1, y1), width pixels thick (1 or more). */
void canvas_line(canvas_t *c, double x0, double y0, double x1, double y1, double width,
                       rgb_t colour);
/* Circle outline of radius r (pixels) centred at (cx, cy), width pixels thick; dashed when dash_px > 0. */
void canvas_circle(canvas_t *c, double cx, double cy, double r, double width, double dash_px,
                         rgb_t colour);
/* Filled triangle. */
void canvas_triangle(canvas_t *c, double x0, double y0, double x1, double y1, double x2,
                           double y2, rgb_t colour);
/*
 * Text with its top-left corner at (x, y), each font pixel drawn as a
 * scale x scale block. Returns the width drawn in pixels.
 */
int canvas_text(canvas_t *c, int x, int y, const char *text, int scale, rgb_t colour);
/* Width in pixels that canvas_text() would use. */
int canvas_text_width(const char *text, int scale);
/* Height in pixels of one line of text at scale. */
int canvas_text_height(int scale);

/*
 * Writes the canvas as an 8-bit RGB PNG. Returns 0, or -1 with a message in
 * err (err_size bytes) when the file cannot be written.
 */
int canvas_write_png(const canvas_t *c, const char *path, char *err, size_t err_size);

#endif /* FLOCK_INSPECT_CANVAS_H */
