/* png: a small PNG writer for render: stored (uncompressed) deflate blocks, no zlib, no
 * lodepng. The file is written to PATH.tmp and renamed into place, so a failed write leaves
 * nothing half-written. */
#ifndef SIL_PNG_H
#define SIL_PNG_H

/* rgb: height rows top to bottom, 3 bytes a pixel. Returns 0, or -1 (errno says why). */
int png_write(const char *path, const unsigned char *rgb, int width, int height);

#endif
