/*
 * png_probe - reads a PNG back with libpng for the flock-inspect tests.
 *
 *   png_probe IN.png OUT.rgb
 *
 * Decodes IN.png (any PNG libpng accepts) to 8-bit RGB, writes the pixels
 * row by row to OUT.rgb and prints "WIDTH HEIGHT" on standard output.
 * Exit status 0, or 1 (with a message) when IN.png is not a valid PNG.
 */
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    png_image image;
    png_bytep buf;
    FILE *out;
    size_t size;

    if (argc != 3) {
        fprintf(stderr, "usage: png_probe IN.png OUT.rgb\n");
        return 2;
    }
    memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, argv[1])) {
        fprintf(stderr, "png_probe: %s: %s\n", argv[1], image.message);
        return 1;
    }
    image.format = PNG_FORMAT_RGB;
    size = PNG_IMAGE_SIZE(image);
    buf = malloc(size);
    if (buf == NULL) {
        png_image_free(&image);
        fprintf(stderr, "png_probe: out of memory\n");
        return 1;
    }
    if (!png_image_finish_read(&image, NULL, buf, 0, NULL)) {
        fprintf(stderr, "png_probe: %s: %s\n", argv[1], image.message);
        free(buf);
        return 1;
    }
    out = fopen(argv[2], "wb");
    if (out == NULL || fwrite(buf, 1, size, out) != size || fclose(out) != 0) {
        fprintf(stderr, "png_probe: cannot write %s\n", argv[2]);
        free(buf);
        return 1;
    }
    printf("%u %u\n", (unsigned)image.width, (unsigned)image.height);
    free(buf);
    return 0;
}
