// Embeds the installed liuw: writes a short MCAP (IMU at rest, a few LiDAR sweeps of a room, ranges), reads it back
// through liuw::io::open_source and feeds the pipeline; prints one line and exits 0 when the pipeline initialised
// and processed the sweeps at rest near the origin.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "liuw/core/pipeline.hpp"
#include "liuw/io/config_yaml.hpp"
#include "liuw/io/sensor_writer.hpp"
#include "liuw/io/source.hpp"

int main() {
  namespace fs = std::filesystem;
  const fs::path bag = fs::temp_directory_path() / "liuw_consumer.mcap";
  {
    liuw::io::WriterOptions o;
    o.format = liuw::io::BagFormat::kMcap;
    auto w = liuw::io::open_writer(bag.string(), o);
    for (int i = 0; i < 600; ++i) {  // 3 s at 200 Hz, level and still
      liuw::ImuSample s;
      s.t = 100.0 + 0.005 * i;
      s.accel = {0.0, 0.0, 9.81};
      w->write_imu(s);
      if (i % 20 == 10) {  // 10 Hz sweeps of the walls, floor and ceiling of a 10 x 8 x 3 m room around the sensor
        liuw::LidarScan scan;
        scan.t_start = s.t;
        for (int k = 0; k < 3600; ++k) {
          const double az = 2.0 * M_PI * k / 3600.0, el = -0.4 + 0.8 * (k % 16) / 15.0;
          const double dx = std::cos(el) * std::cos(az), dy = std::cos(el) * std::sin(az), dz = std::sin(el);
          double r = 1e9;
          for (const double d :
               {dx > 0 ? 5.0 / dx : -5.0 / dx, dy > 0 ? 4.0 / dy : -4.0 / dy, dz > 0 ? 2.0 / dz : -1.0 / dz}) {
            if (d > 0 && d < r) r = d;
          }
          liuw::LidarPoint p;
          p.p_L = Eigen::Vector3f(static_cast<float>(r * dx), static_cast<float>(r * dy), static_cast<float>(r * dz));
          p.dt = static_cast<float>(0.1 * k / 3600.0);
          scan.points.push_back(p);
        }
        w->write_scan(scan);
      }
    }
    w->close();
  }
  liuw::Config cfg = liuw::io::parse_config("uwb: {enabled: false}\nwheel: {enabled: false}\n", "consumer");
  cfg.topics.wheel.clear();
  cfg.topics.uwb_range.clear();
  cfg.topics.uwb_position.clear();
  auto src = liuw::io::open_source(bag.string(), cfg.topics, cfg.lidar);
  liuw::Pipeline pipe(cfg);
  size_t epochs = 0;
  Eigen::Vector3d p_end = Eigen::Vector3d::Zero();
  pipe.on_epoch = [&](const liuw::EpochResult& r) {
    ++epochs;
    p_end = r.p_G_I;
  };
  liuw::io::BagVisitor v;
  v.on_imu = [&](const liuw::ImuSample& s) { pipe.feed_imu(s); };
  v.on_scan = [&](liuw::LidarScan&& s) { pipe.feed_scan(std::move(s)); };
  const liuw::io::BagSummary sum = src->read(v);
  pipe.finish();
  fs::remove(bag);
  std::printf("consumer: %s, %zu IMU, %zu scans read, %zu epochs, end at (%.3f, %.3f, %.3f)\n",
              src->info().format.c_str(), sum.imu, sum.scans, epochs, p_end.x(), p_end.y(), p_end.z());
  return sum.imu == 600 && sum.scans == 30 && epochs >= 10 && p_end.norm() < 0.05 ? 0 : 1;
}
