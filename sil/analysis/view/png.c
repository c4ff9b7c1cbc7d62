/* png: see png.h. */
#include "png.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PNG_STORED_BLOCK 65535u

static uint32_t crc_table[256];
static int crc_ready;

static void crc_init(void)
{
    for (uint32_t n = 0; n < 256u; n++) {
        uint32_t c = n;
        for (int k = 0; k < 8; k++) {
            c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
        }
        crc_table[n] = c;
    }
    crc_ready = 1;
}

static uint32_t crc_update(uint32_t crc, const unsigned char *buf, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        crc = crc_table[(crc ^ buf[i]) & 0xFFu] ^ (crc >> 8);
    }
    return crc;
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

static int write_chunk(FILE *f, const char type[4], const unsigned char *data, size_t len)
{
    unsigned char hdr[8];
    unsigned char crc_be[4];
    put_be32(hdr, (uint32_t)len);
    memcpy(hdr + 4, type, 4);
    uint32_t crc = crc_update(0xFFFFFFFFu, hdr + 4, 4);
    crc = crc_update(crc, data, len) ^ 0xFFFFFFFFu;
    put_be32(crc_be, crc);
    return fwrite(hdr, 1, 8, f) == 8 && (len == 0 || fwrite(data, 1, len, f) == len) &&
           fwrite(crc_be, 1, 4, f) == 4;
}

/* The zlib stream of raw (raw_len bytes) as stored deflate blocks into z; returns its length. */
static size_t zlib_stored(unsigned char *z, const unsigned char *raw, size_t raw_len, size_t n_blocks)
{
    size_t zi = 0;
    z[zi++] = 0x78;
    z[zi++] = 0x01;
    uint32_t s1 = 1u, s2 = 0u;
    for (size_t i = 0; i < raw_len; i++) {
        s1 = (s1 + raw[i]) % 65521u;
        s2 = (s2 + s1) % 65521u;
    }
    size_t pos = 0;
    for (size_t b = 0; b < n_blocks; b++) {
        size_t len = raw_len - pos;
        if (len > PNG_STORED_BLOCK) {
            len = PNG_STORED_BLOCK;
        }
        const int last = (b + 1u == n_blocks);
        z[zi++] = (unsigned char)(last ? 1 : 0);
        z[zi++] = (unsigned char)(len & 0xFFu);
        z[zi++] = (unsigned char)(len >> 8);
        z[zi++] = (unsigned char)(~len & 0xFFu);
        z[zi++] = (unsigned char)((~len >> 8) & 0xFFu);
        memcpy(z + zi, raw + pos, len);
        zi += len;
        pos += len;
    }
    put_be32(z + zi, (s2 << 16) | s1);
    return zi + 4;
}

/* Signature, IHDR, IDAT (z), IEND to PATH.tmp, renamed to path; returns 1 on success. */
static int write_file(const char *path, int width, int height, const unsigned char *z, size_t zi)
{
    unsigned char ihdr[13];
    put_be32(ihdr, (uint32_t)width);
    put_be32(ihdr + 4, (uint32_t)height);
    ihdr[8] = 8;  /* bit depth */
    ihdr[9] = 2;  /* colour type: RGB */
    ihdr[10] = 0; /* deflate */
    ihdr[11] = 0; /* adaptive filtering */
    ihdr[12] = 0; /* no interlace */

    size_t tmp_len = strlen(path) + 8u;
    char *tmp = malloc(tmp_len);
    FILE *f = NULL;
    int ok = 0;
    if (tmp != NULL) {
        snprintf(tmp, tmp_len, "%s.tmp", path);
        f = fopen(tmp, "wb");
    }
    if (f != NULL) {
        static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
        ok = fwrite(sig, 1, 8, f) == 8 && write_chunk(f, "IHDR", ihdr, sizeof ihdr) &&
             write_chunk(f, "IDAT", z, zi) && write_chunk(f, "IEND", NULL, 0);
        ok = (fclose(f) == 0) && ok;
        if (ok) {
            ok = rename(tmp, path) == 0;
        }
        if (!ok) {
            remove(tmp);
        }
    }
    free(tmp);
    return ok;
}

int png_write(const char *path, const unsigned char *rgb, int width, int height)
{
    const size_t row_len = (size_t)width * 3u + 1u; /* filter byte + pixels */
    const size_t raw_len = row_len * (size_t)height;
    const size_t n_blocks = raw_len / PNG_STORED_BLOCK + 1u;
    const size_t z_len = 2u + raw_len + 5u * n_blocks + 4u;
    if (!crc_ready) {
        crc_init();
    }
    unsigned char *raw = malloc(raw_len);
    unsigned char *z = malloc(z_len);
    if (raw == NULL || z == NULL) {
        free(raw);
        free(z);
        return -1;
    }
    for (int r = 0; r < height; r++) {
        raw[(size_t)r * row_len] = 0; /* filter: none */
        memcpy(raw + (size_t)r * row_len + 1u, rgb + (size_t)r * (size_t)width * 3u,
               (size_t)width * 3u);
    }
    const size_t zi = zlib_stored(z, raw, raw_len, n_blocks);
    const int ok = write_file(path, width, height, z, zi);
    free(raw);
    free(z);
    return ok ? 0 : -1;
}
