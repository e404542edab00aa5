// SPDX-License-Identifier: MIT
// Throughput of the whole tracking job (decode + locate + link + velocities) on 20 dense-ball frames of
// 2000×830 px (6,063 balls of 16.7 px, area fraction 0.8) as 8-bit PNGs, 16-bit TIFFs and an MJPEG video, on
// 1 and 2 threads; the decoding alone, the current readers against OpenCV's imread (the previous path); and
// writing the job's tracks.h5.
//
//   ./build/bin/bench_track_job --make /tmp/gf-job        # writes png8/, tif16/, mjpeg.avi, job.yaml once
//   ./build/bin/bench_track_job --frames /tmp/gf-job --benchmark_repetitions=3
//       --benchmark_report_aggregates_only=true
// tools/bench_track_job.sh runs the `grainflow track` CLI (start-up and tracks.h5 included) beside a baseline
// build on the same sequences.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/tracking/frames.hpp"
#include "grainflow/tracking/synthetic.hpp"
#include "grainflow/tracking/track.hpp"

using namespace grainflow;
using namespace grainflow::tracking;
namespace fs = std::filesystem;

namespace {

constexpr int kFrames = 20, kWidth = 2000, kHeight = 830;
const char* kJobYaml = "tracking: {diameter_px: 17}\nvelocity: {frame_span: 2}\n";

cv::Mat to_mat(const Image& img, int depth) {
  cv::Mat out;
  cv::Mat(img.height, img.width, CV_32F, const_cast<float*>(img.pixels.data()))
      .convertTo(out, depth, depth == CV_16U ? 65535.0 : 255.0);
  return out;
}

// The sequence, sheared and swirled by up to 1.7 px per frame, in the three containers.
int make(const fs::path& dir) {
  fs::create_directories(dir / "png8");
  fs::create_directories(dir / "tif16");
  std::vector<Disc> discs = dense_packing(Packing2DParams{});
  FlowField flow;
  flow.y0_px = kHeight / 2.0;
  flow.shear_per_frame = 0.002;
  flow.swirl_amplitude_px = 0.8;
  flow.swirl_wavelength_px = 500;
  cv::VideoWriter video((dir / "mjpeg.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                        cv::Size(kWidth, kHeight), false);
  if (!video.isOpened()) return std::fprintf(stderr, "cannot write %s\n", (dir / "mjpeg.avi").c_str()), 1;
  for (int f = 0; f < kFrames; ++f) {
    const Image img = render_balls(discs, kWidth, kHeight, BallLook{}, SensorParams{}, std::uint64_t(f + 1));
    char name[32];
    std::snprintf(name, sizeof name, "frame%05d", f);
    const cv::Mat m8 = to_mat(img, CV_8U);
    cv::imwrite((dir / "png8" / (std::string(name) + ".png")).string(), m8);
    cv::imwrite((dir / "tif16" / (std::string(name) + ".tif")).string(), to_mat(img, CV_16U));  // LZW
    video.write(m8);
    discs = advect(discs, flow, 1.0);
  }
  std::FILE* yaml = std::fopen((dir / "job.yaml").c_str(), "w");
  if (!yaml) return 1;
  std::fputs(kJobYaml, yaml);
  std::fclose(yaml);
  std::printf("wrote %d frames of %dx%d px (%zu balls) into %s\n", kFrames, kWidth, kHeight, discs.size(), dir.c_str());
  return 0;
}

std::vector<fs::path> files_of(const fs::path& folder) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(folder)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// The previous reader: OpenCV's imread, then grey float in [0, 1] (what mat_to_image did after it).
void decode_opencv(benchmark::State& state, fs::path folder) {
  const auto files = files_of(folder);
  std::size_t k = 0;
  cv::Mat f;
  for (auto _ : state) {
    const cv::Mat m = cv::imread(files[k++ % files.size()].string(), cv::IMREAD_UNCHANGED);
    m.convertTo(f, CV_32F, m.depth() == CV_16U ? 1.0 / 65535.0 : 1.0 / 255.0);
    benchmark::DoNotOptimize(f.data);
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

// The current reader (libspng, libtiff, the video module), per frame, through FrameSource.
void decode_frame_source(benchmark::State& state, fs::path input) {
  FrameSource src(input);
  Frame frame;
  for (auto _ : state) {
    if (!src.next(frame)) {
      state.PauseTiming();
      src = FrameSource(input);
      state.ResumeTiming();
      src.next(frame);
    }
    benchmark::DoNotOptimize(frame.image.pixels.data());
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

// The whole job in-process (no start-up, no tracks.h5): frames/s of wall time.
void whole_job(benchmark::State& state, fs::path input, int threads) {
  const TrackConfig cfg = read_track_config(ConfigDocument::from_string(kJobYaml, "job.yaml"));
  std::size_t rows = 0;
  for (auto _ : state) {
    const TrackTable t = track_frames(input, cfg, RunOptions{true, threads});
    rows = t.rows();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(double(state.iterations()) * kFrames, benchmark::Counter::kIsRate);
  state.counters["rows"] = double(rows);
}

// Writing tracks.h5 (deflate level 1 on every dataset of more than 4,096 values) of the 8-bit job's tracks:
// the part of a CLI job that the in-process figures above leave out.
void write_tracks(benchmark::State& state, fs::path input) {
  const TrackConfig cfg = read_track_config(ConfigDocument::from_string(kJobYaml, "job.yaml"));
  const TrackTable t = track_frames(input, cfg, RunOptions{true, 1});
  const fs::path out = fs::temp_directory_path() / "bench_track_job_tracks.h5";
  for (auto _ : state) write_tracks_h5(t, out);
  fs::remove(out);
  state.counters["rows"] = double(t.rows());
}

void register_all(const fs::path& dir) {
  const auto ms = benchmark::kMillisecond;
  benchmark::RegisterBenchmark("decode/png8/opencv_imread", decode_opencv, dir / "png8")->Unit(ms);
  benchmark::RegisterBenchmark("decode/png8/frame_source", decode_frame_source, dir / "png8")->Unit(ms);
  benchmark::RegisterBenchmark("decode/tif16/opencv_imread", decode_opencv, dir / "tif16")->Unit(ms);
  benchmark::RegisterBenchmark("decode/tif16/frame_source", decode_frame_source, dir / "tif16")->Unit(ms);
  benchmark::RegisterBenchmark("decode/mjpeg/frame_source", decode_frame_source, dir / "mjpeg.avi")->Unit(ms);
  for (const char* input : {"png8", "tif16", "mjpeg.avi"})
    for (int threads : {1, 2})
      benchmark::RegisterBenchmark(("job/" + std::string(input) + "/threads:" + std::to_string(threads)).c_str(),
                                   whole_job, dir / input, threads)
          ->Unit(ms)
          ->UseRealTime()
          ->Iterations(3);
  benchmark::RegisterBenchmark("write/tracks_h5", write_tracks, dir / "png8")->Unit(ms);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--make") == 0) return make(argv[2]);
  if (argc < 3 || std::strcmp(argv[1], "--frames") != 0) {
    std::fprintf(stderr, "usage: %s --make DIR | --frames DIR [benchmark flags]\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[2];
  if (!fs::is_directory(dir / "png8")) {
    std::fprintf(stderr, "%s: no png8/ in it; run %s --make %s first\n", dir.c_str(), argv[0], dir.c_str());
    return 2;
  }
  argv[2] = argv[0];
  argc -= 2;
  argv += 2;
  register_all(dir);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
