// SPDX-License-Identifier: MIT
// The inflate step of PNG decoding alone, zlib against libdeflate and ISA-L, on the IDAT streams of real PNG
// files (IDAT chunks concatenated, inflated in one call into a buffer of the size IHDR gives); and the chunk
// CRC-32 of the same bytes with each library. Every inflater's output is compared byte for byte with zlib's.
//
//   ./build/bin/bench_inflate [--rounds N] FILE_OR_DIR...
//   e.g. ./build/bin/bench_inflate /tmp/gf-job/png8 data_samples/experiment/frames
// Prints, per input group (each argument), the median over N rounds (default 15) of CPU ms per file.
#include <isa-l/crc.h>
#include <isa-l/igzip_lib.h>
#include <libdeflate.h>
#include <time.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Stream {
  std::string name;
  std::vector<unsigned char> idat;  // the concatenated IDAT payloads: one zlib stream
  std::size_t raw_bytes = 0;        // height × (1 + row bytes): filter byte + samples per row
};

std::uint32_t be32(const unsigned char* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
}

// Only non-interlaced PNGs are measured: an interlaced image's raw size is not one product.
bool read_stream(const fs::path& path, Stream& out) {
  std::ifstream f(path, std::ios::binary);
  const std::vector<unsigned char> b{std::istreambuf_iterator<char>(f), {}};
  if (b.size() < 33 || std::memcmp(b.data() + 1, "PNG", 3) != 0) return false;
  const std::uint32_t w = be32(&b[16]), h = be32(&b[20]);
  const int depth = b[24], colour = b[25], interlace = b[28];
  const int channels = colour == 0 ? 1 : colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
  if (interlace != 0) return false;
  out.name = path.string();
  out.raw_bytes = std::size_t(h) * (1 + (std::size_t(w) * channels * depth + 7) / 8);
  for (std::size_t at = 8; at + 12 <= b.size();) {
    const std::uint32_t len = be32(&b[at]);
    if (at + 12 + len > b.size()) return false;
    if (std::memcmp(&b[at + 4], "IDAT", 4) == 0) out.idat.insert(out.idat.end(), &b[at + 8], &b[at + 8 + len]);
    at += 12 + len;
  }
  return !out.idat.empty();
}

double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

using Inflater = std::function<bool(const Stream&, std::vector<unsigned char>&)>;

bool inflate_zlib(const Stream& s, std::vector<unsigned char>& out) {
  uLongf n = uLongf(out.size());
  return uncompress(out.data(), &n, s.idat.data(), uLong(s.idat.size())) == Z_OK && n == out.size();
}

bool inflate_libdeflate(libdeflate_decompressor* d, const Stream& s, std::vector<unsigned char>& out) {
  return libdeflate_zlib_decompress(d, s.idat.data(), s.idat.size(), out.data(), out.size(), nullptr) ==
         LIBDEFLATE_SUCCESS;
}

bool inflate_isal(inflate_state* st, const Stream& s, std::vector<unsigned char>& out) {
  isal_inflate_init(st);
  st->crc_flag = ISAL_ZLIB;  // parses the zlib header and checks the Adler-32 trailer
  st->next_in = const_cast<unsigned char*>(s.idat.data());
  st->avail_in = std::uint32_t(s.idat.size());
  st->next_out = out.data();
  st->avail_out = std::uint32_t(out.size());
  return isal_inflate(st) == ISAL_DECOMP_OK && st->block_state == ISAL_BLOCK_FINISH && st->avail_out == 0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median over rounds of CPU ms per stream; false if an output differs from zlib's.
double time_inflater(const std::vector<Stream>& streams, const Inflater& inflate, int rounds, bool& same) {
  std::vector<unsigned char> out, ref;
  std::vector<double> per_round;
  for (int r = 0; r < rounds; ++r) {
    const double t0 = cpu_ms();
    for (const auto& s : streams) {
      out.resize(s.raw_bytes);
      if (!inflate(s, out)) same = false;
    }
    per_round.push_back((cpu_ms() - t0) / double(streams.size()));
  }
  for (const auto& s : streams) {  // the check, outside the timing
    out.assign(s.raw_bytes, 0);
    ref.assign(s.raw_bytes, 1);
    same = same && inflate(s, out) && inflate_zlib(s, ref) && out == ref;
  }
  return median(per_round);
}

double time_crc(const std::vector<Stream>& streams, std::uint32_t (*crc)(const Stream&), int rounds) {
  std::vector<double> per_round;
  std::uint32_t sink = 0;
  for (int r = 0; r < rounds; ++r) {
    const double t0 = cpu_ms();
    for (const auto& s : streams) sink ^= crc(s);
    per_round.push_back((cpu_ms() - t0) / double(streams.size()));
  }
  if (sink == 0x12345678) std::puts("");  // keeps the sums alive
  return median(per_round);
}

void run_group(const std::string& label, const std::vector<Stream>& streams, int rounds) {
  std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> d(libdeflate_alloc_decompressor(),
                                                                                 libdeflate_free_decompressor);
  auto state = std::make_unique<inflate_state>();
  std::size_t in = 0, raw = 0;
  for (const auto& s : streams) in += s.idat.size(), raw += s.raw_bytes;
  std::printf("%s: %zu files, %.2f MB compressed, %.2f MB raw per file\n", label.c_str(), streams.size(),
              double(in) / double(streams.size()) * 1e-6, double(raw) / double(streams.size()) * 1e-6);
  bool same = true;
  const double z = time_inflater(streams, inflate_zlib, rounds, same);
  const double l = time_inflater(
      streams, [&](const Stream& s, std::vector<unsigned char>& o) { return inflate_libdeflate(d.get(), s, o); },
      rounds, same);
  const double i = time_inflater(
      streams, [&](const Stream& s, std::vector<unsigned char>& o) { return inflate_isal(state.get(), s, o); }, rounds,
      same);
  std::printf("  inflate  zlib %.3f ms  libdeflate %.3f ms (%.2fx)  ISA-L %.3f ms (%.2fx)  outputs %s\n", z, l, z / l,
              i, z / i, same ? "identical" : "DIFFERENT");
  const double cz = time_crc(
      streams, [](const Stream& s) { return std::uint32_t(crc32(0, s.idat.data(), uInt(s.idat.size()))); }, rounds);
  const double cl = time_crc(
      streams, [](const Stream& s) { return libdeflate_crc32(0, s.idat.data(), s.idat.size()); }, rounds);
  const double ci = time_crc(
      streams, [](const Stream& s) { return crc32_gzip_refl(0, s.idat.data(), s.idat.size()); }, rounds);
  std::printf("  crc32    zlib %.3f ms  libdeflate %.3f ms  ISA-L %.3f ms\n", cz, cl, ci);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 15, first = 1;
  if (argc > 2 && std::strcmp(argv[1], "--rounds") == 0) rounds = std::max(1, std::atoi(argv[2])), first = 3;
  if (first >= argc) {
    std::fprintf(stderr, "usage: %s [--rounds N] FILE_OR_DIR...\n", argv[0]);
    return 2;
  }
  for (int a = first; a < argc; ++a) {
    std::vector<fs::path> files;
    if (fs::is_directory(argv[a])) {
      for (const auto& e : fs::directory_iterator(argv[a]))
        if (e.path().extension() == ".png") files.push_back(e.path());
    } else {
      files.push_back(argv[a]);
    }
    std::sort(files.begin(), files.end());
    std::vector<Stream> streams;
    for (const auto& f : files) {
      Stream s;
      if (read_stream(f, s)) streams.push_back(std::move(s));
    }
    if (streams.empty()) {
      std::fprintf(stderr, "%s: no non-interlaced PNG with IDAT data\n", argv[a]);
      return 2;
    }
    run_group(argv[a], streams, rounds);
  }
  return 0;
}
