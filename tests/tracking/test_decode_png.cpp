// SPDX-License-Identifier: MIT
// The fast grey PNG decoder (one-shot inflate + our own unfiltering): pixels equal to the values written, and
// to OpenCV's and libspng's decode, bit for bit, for every filter type, several zlib levels, 8 and 16 bits and
// odd sizes; files it does not take go to libspng; damaged files are InputErrors naming the file (exit 2).
#include <spng.h>
#include <zlib.h>
#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <set>

#include "../../tracking/src/png_reader.hpp"
#include "../support/cli_run.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/image_io.hpp"
#include "test_track_support.hpp"

using namespace grainflow;
using namespace grainflow::tracking;
using Bytes = std::vector<unsigned char>;

namespace {

// Samples of a w × h grey image (values up to 2^bits − 1): a ramp with noise, so that neighbours differ and
// every filter has work; the values themselves are the truth the decoders are held to.
std::vector<std::uint16_t> samples(int w, int h, int bits, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int full = (1 << bits) - 1;
  std::vector<std::uint16_t> v(std::size_t(w) * std::size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      v[std::size_t(y) * std::size_t(w) + std::size_t(x)] =
          std::uint16_t(std::clamp(full * (x + 2 * y) / (w + 2 * h) + int(rng() % 61) - 30, 0, full));
  return v;
}

// The samples as PNG stores them: one byte, or two big-endian bytes, per pixel.
Bytes png_rows(const std::vector<std::uint16_t>& v, int bits) {
  Bytes b;
  for (std::uint16_t s : v) {
    if (bits == 16) b.push_back(std::uint8_t(s >> 8));
    b.push_back(std::uint8_t(s & 0xff));
  }
  return b;
}

// libspng's encoder, restricted to one filter type (SPNG_FILTER_CHOICE_*) at a zlib level.
Bytes encode_spng(const std::vector<std::uint16_t>& v, int w, int h, int bits, int filter_choice, int level,
                  bool interlaced = false) {
  std::unique_ptr<spng_ctx, void (*)(spng_ctx*)> ctx(spng_ctx_new(SPNG_CTX_ENCODER), spng_ctx_free);
  REQUIRE(ctx);
  spng_ihdr ihdr{std::uint32_t(w),
                 std::uint32_t(h),
                 std::uint8_t(bits),
                 SPNG_COLOR_TYPE_GRAYSCALE,
                 0,
                 0,
                 std::uint8_t(interlaced ? SPNG_INTERLACE_ADAM7 : SPNG_INTERLACE_NONE)};
  REQUIRE(spng_set_option(ctx.get(), SPNG_ENCODE_TO_BUFFER, 1) == 0);
  REQUIRE(spng_set_option(ctx.get(), SPNG_FILTER_CHOICE, filter_choice) == 0);
  REQUIRE(spng_set_option(ctx.get(), SPNG_IMG_COMPRESSION_LEVEL, level) == 0);
  REQUIRE(spng_set_ihdr(ctx.get(), &ihdr) == 0);
  // SPNG_FMT_PNG takes 16-bit samples in host byte order.
  Bytes rows;
  for (std::uint16_t s : v) {
    if (bits == 8)
      rows.push_back(std::uint8_t(s));
    else
      rows.insert(rows.end(), reinterpret_cast<const unsigned char*>(&s),
                  reinterpret_cast<const unsigned char*>(&s) + 2);
  }
  REQUIRE(spng_encode_image(ctx.get(), rows.data(), rows.size(), SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE) == 0);
  std::size_t len = 0;
  int err = 0;
  std::unique_ptr<void, void (*)(void*)> buf(spng_get_png_buffer(ctx.get(), &len, &err), free);
  REQUIRE(err == 0);
  const auto* p = static_cast<const unsigned char*>(buf.get());
  return Bytes(p, p + len);
}

std::uint32_t be32(const unsigned char* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
}

// The filter-type byte of every row, read back with zlib: proof of which filters a file exercises.
std::set<int> filter_types(const Bytes& png, int w, int h, int bits) {
  Bytes idat;
  for (std::size_t at = 8; at + 12 <= png.size(); at += 12 + be32(&png[at]))
    if (std::memcmp(&png[at + 4], "IDAT", 4) == 0) idat.insert(idat.end(), &png[at + 8], &png[at + 8] + be32(&png[at]));
  const std::size_t row = 1 + std::size_t(w) * std::size_t(bits / 8);
  Bytes raw(row * std::size_t(h));
  uLongf n = uLongf(raw.size());
  REQUIRE(uncompress(raw.data(), &n, idat.data(), uLong(idat.size())) == Z_OK);
  std::set<int> types;
  for (int y = 0; y < h; ++y) types.insert(raw[std::size_t(y) * row]);
  return types;
}

// PNG's CRC-32 bit by bit (ISO 3309 / ITU-T V.42, reflected 0xEDB88320), independent of the decoder's.
std::uint32_t crc32_bitwise(const unsigned char* p, std::size_t n) {
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void put32(Bytes& b, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(std::uint8_t(v >> s));
}

void put_chunk(Bytes& png, const char* type, const Bytes& data) {
  put32(png, std::uint32_t(data.size()));
  const std::size_t start = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), data.begin(), data.end());
  put32(png, crc32_bitwise(&png[start], png.size() - start));
}

// A PNG put together here from filtered rows (each with its filter-type byte), compressed by zlib at `level`
// and cut into IDAT chunks of `idat_bytes`; `extra` chunks (type, data) go between IHDR and IDAT.
Bytes build_png(int w, int h, int bits, const Bytes& filtered, int level, std::size_t idat_bytes,
                const std::vector<std::pair<std::string, Bytes>>& extra = {}, int interlace = 0) {
  Bytes png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  Bytes ihdr;
  put32(ihdr, std::uint32_t(w));
  put32(ihdr, std::uint32_t(h));
  ihdr.insert(ihdr.end(), {std::uint8_t(bits), 0, 0, 0, std::uint8_t(interlace)});
  put_chunk(png, "IHDR", ihdr);
  for (const auto& [type, data] : extra) put_chunk(png, type.c_str(), data);
  uLongf n = compressBound(uLong(filtered.size()));
  Bytes z(n);
  REQUIRE(compress2(z.data(), &n, filtered.data(), uLong(filtered.size()), level) == Z_OK);
  z.resize(n);
  for (std::size_t at = 0; at < z.size(); at += idat_bytes)
    put_chunk(png, "IDAT", Bytes(z.begin() + long(at), z.begin() + long(std::min(z.size(), at + idat_bytes))));
  put_chunk(png, "IEND", {});
  return png;
}

// Rows with filter type 0 (None): the filtered bytes are the samples.
Bytes unfiltered_rows(const std::vector<std::uint16_t>& v, int w, int h, int bits) {
  const Bytes rows = png_rows(v, bits);
  const std::size_t n = std::size_t(w) * std::size_t(bits / 8);
  Bytes out;
  for (int y = 0; y < h; ++y) {
    out.push_back(0);
    out.insert(out.end(), rows.begin() + long(std::size_t(y) * n), rows.begin() + long(std::size_t(y + 1) * n));
  }
  return out;
}

// The samples as a CV_8UC1 or CV_16UC1 matrix: the truth the decoders are held to.
cv::Mat truth_mat(const std::vector<std::uint16_t>& v, int w, int h, int bits) {
  cv::Mat m(h, w, bits == 16 ? CV_16UC1 : CV_8UC1);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (bits == 16)
      m.ptr<std::uint16_t>()[i] = v[i];
    else
      m.data[i] = std::uint8_t(v[i]);
  }
  return m;
}

// A frame's float pixels from its samples, by the scaling every reader applies (OpenCV's convertTo).
std::vector<float> expected_pixels(const cv::Mat& samples) {
  cv::Mat f;
  samples.convertTo(f, CV_32F, samples.depth() == CV_16U ? 1.0 / 65535.0 : 1.0 / 255.0);
  return std::vector<float>(f.ptr<float>(), f.ptr<float>() + f.total());
}

bool same_floats(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void write_file(const std::filesystem::path& p, const Bytes& b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

detail::PngDecoder decoder_of(const Bytes& png, cv::Mat& out) { return detail::decode_grey_png(png, "t.png", out); }

// libspng's own decode of the same bytes (the decoder used for every grey PNG before), host byte order.
cv::Mat libspng_decode(const Bytes& png, int w, int h, int bits) {
  std::unique_ptr<spng_ctx, void (*)(spng_ctx*)> ctx(spng_ctx_new(0), spng_ctx_free);
  REQUIRE(spng_set_png_buffer(ctx.get(), png.data(), png.size()) == 0);
  cv::Mat m(h, w, bits == 16 ? CV_16UC1 : CV_8UC1);
  REQUIRE(spng_decode_image(ctx.get(), m.data, m.total() * m.elemSize(), SPNG_FMT_RAW, 0) == 0);
  if (bits == 16)
    for (auto& s : cv::Mat_<std::uint16_t>(m)) s = std::uint16_t(s >> 8 | s << 8);
  return m;
}

bool same_mat(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

}  // namespace

TEST_CASE(
    "decode: fast PNG path — every filter type, zlib levels 0/1/6/9, 8 and 16 bit, odd sizes: the values "
    "written, and OpenCV's and libspng's pixels, bit for bit",
    "[decode]") {
  test::ScratchDir dir("decode-png");
  const std::pair<int, int> filters[] = {{SPNG_FILTER_CHOICE_NONE, 0},  {SPNG_FILTER_CHOICE_SUB, 1},
                                         {SPNG_FILTER_CHOICE_UP, 2},    {SPNG_FILTER_CHOICE_AVG, 3},
                                         {SPNG_FILTER_CHOICE_PAETH, 4}, {SPNG_FILTER_CHOICE_ALL, -1}};
  int files = 0;
  for (int bits : {8, 16})
    for (auto [w, h] : {std::pair{203, 117}, {1, 5}, {3, 2}, {64, 1}})
      for (auto [choice, type] : filters)
        for (int level : {0, 1, 6, 9}) {
          INFO(bits << " bit, " << w << " x " << h << ", filter choice " << choice << ", level " << level);
          const auto v = samples(w, h, bits, std::uint64_t(w * 131 + h + bits + level));
          const Bytes png = encode_spng(v, w, h, bits, choice, level);
          // A single-filter choice puts that type on every row; ALL lets libspng mix them, row by row.
          const std::set<int> types = filter_types(png, w, h, bits);
          if (type >= 0 && w > 1) CHECK(types == std::set<int>{type});
          if (type < 0 && w == 203) CHECK(types.size() >= 2);
          cv::Mat mine;
          REQUIRE(decoder_of(png, mine) == detail::PngDecoder::fast);
          CHECK(same_mat(mine, libspng_decode(png, w, h, bits)));
          const auto path = dir / ("f" + std::to_string(files++) + ".png");
          write_file(path, png);
          CHECK(same_mat(mine, truth_mat(v, w, h, bits)));
          CHECK(same_mat(mine, cv::imread(path.string(), cv::IMREAD_UNCHANGED)));
          // Through the public reader: the written values scaled as every frame is (mat_to_image).
          const Image img = read_image(path);
          CHECK(same_floats(img.pixels, expected_pixels(truth_mat(v, w, h, bits))));
        }
}

TEST_CASE(
    "decode: fast PNG path takes split IDAT and ancillary chunks; interlaced files go to libspng, with the "
    "same pixels",
    "[decode]") {
  const int w = 37, h = 29;
  for (int bits : {8, 16}) {
    INFO(bits << " bit");
    const auto v = samples(w, h, bits, 3);
    const Bytes rows = unfiltered_rows(v, w, h, bits);
    const cv::Mat truth = truth_mat(v, w, h, bits);
    cv::Mat out;
    // One byte per IDAT chunk, and text and time chunks before them.
    const Bytes split = build_png(w, h, bits, rows, 6, 1, {{"tEXt", {'a', 0, 'b'}}, {"tIME", Bytes(7, 1)}});
    CHECK(decoder_of(split, out) == detail::PngDecoder::fast);
    CHECK(same_mat(out, truth));
    // An interlaced image (Adam7) is decoded by libspng.
    const Bytes interlaced = encode_spng(v, w, h, bits, SPNG_FILTER_CHOICE_ALL, 6, true);
    CHECK(decoder_of(interlaced, out) == detail::PngDecoder::libspng);
    CHECK(same_mat(out, truth));
    CHECK(same_mat(out, cv::imdecode(interlaced, cv::IMREAD_UNCHANGED)));
    // Bytes after IEND, or a critical chunk it does not know: left to libspng, which decodes the first and
    // rejects the second (a decoder must refuse unknown critical chunks).
    Bytes trailing = split;
    trailing.push_back(0);
    CHECK(decoder_of(trailing, out) == detail::PngDecoder::libspng);
    CHECK(same_mat(out, truth));
    CHECK_THROWS_AS(decoder_of(build_png(w, h, bits, rows, 6, 64, {{"ABCD", {1}}}), out), InputError);
    // A chunk type that is not four letters is left to libspng too (which skips it, as before).
    CHECK(decoder_of(build_png(w, h, bits, rows, 6, 64, {{"a1cd", {1}}}), out) == detail::PngDecoder::libspng);
    CHECK(same_mat(out, truth));
  }
}

TEST_CASE("decode: damaged PNGs are InputErrors naming the file, from either decoder; the CLI exits 2", "[decode]") {
  test::ScratchDir dir("decode-bad");
  const int w = 41, h = 23;
  const auto v = samples(w, h, 8, 11);
  const Bytes rows = unfiltered_rows(v, w, h, 8);
  const Bytes good = build_png(w, h, 8, rows, 6, 64);
  cv::Mat out;
  REQUIRE(decoder_of(good, out) == detail::PngDecoder::fast);

  std::vector<std::pair<std::string, Bytes>> bad;
  // What libspng (and so the reader before) accepts is still accepted, through libspng: a file cut just
  // before IEND (all image data there; libspng does not read on), and a zlib stream holding more bytes than
  // the image.
  Bytes long_rows = rows;
  long_rows.push_back(0);
  for (const Bytes& lenient : {Bytes(good.begin(), good.end() - 12), build_png(w, h, 8, long_rows, 6, 64)}) {
    CHECK(decoder_of(lenient, out) == detail::PngDecoder::libspng);
    CHECK(same_mat(out, truth_mat(v, w, h, 8)));
  }
  for (std::size_t cut : {good.size() - 20, good.size() / 2, std::size_t(40), std::size_t(20)})
    bad.emplace_back("truncated_" + std::to_string(cut) + ".png", Bytes(good.begin(), good.begin() + long(cut)));
  Bytes flipped = good;
  flipped[good.size() / 2] ^= 0x10;  // inside IDAT: the chunk's CRC no longer matches
  bad.emplace_back("crc.png", flipped);
  Bytes bad_filter = rows;
  bad_filter[std::size_t(5) * (w + 1)] = 7;  // row 5's filter type: none such
  bad.emplace_back("filter.png", build_png(w, h, 8, bad_filter, 6, 64));
  Bytes short_rows(rows.begin(), rows.end() - 1);  // the stream inflates to one byte fewer than the image
  bad.emplace_back("short.png", build_png(w, h, 8, short_rows, 6, 64));
  // A zlib stream whose Adler-32 is wrong, the chunk CRC made right around it.
  Bytes adler = build_png(w, h, 8, rows, 0, 1 << 20);
  const std::size_t idat_at = 33, idat_len = be32(&adler[idat_at]);
  adler[idat_at + 8 + idat_len - 1] ^= 1;
  const std::uint32_t crc = crc32_bitwise(&adler[idat_at + 4], idat_len + 4);
  for (int k = 0; k < 4; ++k) adler[idat_at + 8 + idat_len + std::size_t(k)] = std::uint8_t(crc >> (24 - 8 * k));
  bad.emplace_back("adler.png", adler);
  // A header of 65536 × 65536 pixels over 1 KB of data: refused before a 4 GB buffer is allocated.
  Bytes huge = build_png(65536, 65536, 8, Bytes(1000, 0), 9, 1 << 20);
  bad.emplace_back("huge.png", huge);
  // The same interlaced goes to libspng, which is guarded alike.
  bad.emplace_back("huge_interlaced.png", build_png(65536, 65536, 16, Bytes(1000, 0), 9, 1 << 20, {}, 1));

  for (const auto& [name, bytes] : bad) {
    INFO(name);
    write_file(dir / name, bytes);
    CHECK_THROWS_WITH(read_image(dir / name), Catch::Contains(name));
    CHECK_THROWS_AS(read_image(dir / name), InputError);
  }
  for (const char* name : {"huge.png", "huge_interlaced.png"})
    CHECK_THROWS_WITH(read_image(dir / name), Catch::Contains("too few for 65536 x 65536 pixels"));
  // Through the CLI, in a folder of frames: exit 2, the file named.
  test::ScratchDir seq("decode-bad-seq");
  write_file(seq / "frame_000.png", good);
  write_file(seq / "frame_001.png", flipped);
  std::ofstream(seq / "c.yaml") << "tracking: {diameter_px: 5}\n";
  const auto r = test::run_cli("track '" + seq.path().string() + "' -c '" + (seq / "c.yaml").string() + "' -o '" +
                               (seq / "t.h5").string() + "' --quiet");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("frame_001.png"));
}
