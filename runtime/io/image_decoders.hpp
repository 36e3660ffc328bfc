#pragma once
// The decoders behind readImage8 and the conversion to 8-bit BGR they share. Each takes the
// whole file and the path its errors name.
#include <cstdint>
#include <string>
#include <vector>

#include "cogstereo/io.hpp"

namespace cogstereo {

// Interleaved samples, 1 (grey), 2 (grey, alpha), 3 (RGB) or 4 (RGBA) channels, as readImage8
// returns them, which is what the OpenCV-based reader gave: 16-bit samples become round(v / 257)
// (OpenCV's convertTo(CV_8U, 1 / 257.0)), grey is copied into B, G and R, alpha is dropped.
Image8 bgr8FromSamples(const uint8_t* samples, int height, int width, int channels);
Image8 bgr8FromSamples(const uint16_t* samples, int height, int width, int channels);

// PNG (1 to 16 bit, any colour type, interlaced or not), JPEG (baseline and progressive) and
// uncompressed BMP through stb_image. Throws Error(Io) with stb_image's reason on failure.
Image8 decodeWithStb(const std::vector<unsigned char>& file, const std::string& path);

// A PNG's signature; then every chunk's length and CRC up to IEND, an Error(Io) naming the
// chunk otherwise (stb_image checks neither).
bool isPng(const std::vector<unsigned char>& file);
void checkPngChunks(const std::vector<unsigned char>& file, const std::string& path);

// A JPEG's signature; then each Huffman table's code count, at most 256, an Error(Io) otherwise
// (stb_image writes out of bounds past that).
bool isJpeg(const std::vector<unsigned char>& file);
void checkJpegHuffmanTables(const std::vector<unsigned char>& file, const std::string& path);

// Binary PGM (P5) and PPM (P6): maxval up to 255 gives 8-bit samples, up to 65535 16-bit
// big-endian ones, taken as stored (not rescaled to maxval), as OpenCV reads them.
Image8 decodePnm(const std::vector<unsigned char>& file, const std::string& path);

}  // namespace cogstereo
