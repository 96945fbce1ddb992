/*
 * font.h - the small built-in bitmap font used to draw text into PNG pictures.
 * 5 columns x 8 rows per glyph (the last for descenders), printable ASCII only; other bytes draw blank.
 */
#ifndef FLOCK_INSPECT_FONT_H
#define FLOCK_INSPECT_FONT_H

#define FLOCK_FONT_W 5
#define FLOCK_FONT_H 8
/* Horizontal advance of one character (glyph plus one blank column). */
#define FLOCK_FONT_ADVANCE 6

/* 1 when pixel (col, row) of character c is set, else 0 (also out of range). */
int font_pixel(char c, int col, int row);

#endif /* FLOCK_INSPECT_FONT_H */
