// drivers/decode/decode.hpp — pure raw-frame decoders shared by the camera drivers and `headcount decode`.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hal/camera.hpp"

namespace hc::drivers::decode {

// Colour filter layout, named by the colours of the top-left 2x2 tile read row by row.
enum class Bayer : std::uint8_t { none = 0, rggb, grbg, gbrg, bggr };

// "RGGB"/"rggb"... -> pattern; "none"/"mono"/"YYYY" -> Bayer::none. false on anything else.
bool parse_bayer(std::string_view text, Bayer& out);
const char* to_string(Bayer b);

// All functions below: no allocation, no floating point; pointers are row starts, strides in
// bytes; source and destination must not overlap. Preconditions are the caller's (asserted).

// Bumblebee2 stereo-interleaved 16-bit: each 2-byte pixel holds byte 0 = RIGHT camera,
// byte 1 = LEFT camera (the order Point Grey's libdc1394 examples deinterleave).
void deinterleave_bb2(const std::uint8_t* src, std::size_t src_stride, int width, int height, std::uint8_t* left,
                      std::size_t left_stride, std::uint8_t* right, std::size_t right_stride);
// The inverse (tests, simulated raw dumps).
void interleave_bb2(const std::uint8_t* left, std::size_t left_stride, const std::uint8_t* right,
                    std::size_t right_stride, int width, int height, std::uint8_t* dst, std::size_t dst_stride);

// Integer bilinear demosaic of a one-byte-per-pixel mosaic into RGB8. Borders are mirrored
// about the edge pixel (which keeps the Bayer phase). Exact (to rounding) for images whose
// colour planes are linear in x and y, away from the one-pixel border. width, height >= 2.
void demosaic_bilinear(const std::uint8_t* src, std::size_t src_stride, int width, int height, Bayer pattern,
                       std::uint8_t* rgb, std::size_t rgb_stride);
// Samples an RGB8 image through the colour filter (tests, simulated raw dumps).
void mosaic(const std::uint8_t* rgb, std::size_t rgb_stride, int width, int height, Bayer pattern,
            std::uint8_t* dst, std::size_t dst_stride);

// Integer BT.601 luma, Y = (77 R + 150 G + 29 B + 128) >> 8.
void rgb_to_grey(const std::uint8_t* rgb, std::size_t rgb_stride, int width, int height, std::uint8_t* grey,
                 std::size_t grey_stride);
void grey_to_rgb(const std::uint8_t* grey, std::size_t grey_stride, int width, int height, std::uint8_t* rgb,
                 std::size_t rgb_stride);

// One YUYV row of `width` pixels (width even) to RGB8 (BT.601 limited range, integer) or to
// grey (the Y samples as they are).
void yuyv_row_to_rgb(const std::uint8_t* yuyv, int width, std::uint8_t* rgb);
void yuyv_row_to_grey(const std::uint8_t* yuyv, int width, std::uint8_t* grey);

// Side-by-side stereo: the source frame is (2 * width) x height; columns [0, width) are the
// first view, [width, 2 * width) the second. `swap` = the first view is the RIGHT camera.
// Output format rgb8 or gray8 per `out`.
void split_sbs_yuyv(const std::uint8_t* src, std::size_t src_stride, int width, int height, hal::PixelFormat out,
                    bool swap, std::uint8_t* left, std::size_t left_stride, std::uint8_t* right,
                    std::size_t right_stride);
void split_sbs_grey(const std::uint8_t* src, std::size_t src_stride, int width, int height, hal::PixelFormat out,
                    bool swap, std::uint8_t* left, std::size_t left_stride, std::uint8_t* right,
                    std::size_t right_stride);

}  // namespace hc::drivers::decode
