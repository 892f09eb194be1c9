// The fuzz harnesses, shared by the libFuzzer targets and by the gtest that replays tests/io/corpus/.
// Each returns normally for accepted or cleanly rejected input and calls std::abort() when an invariant of the
// output is broken; any other crash (ASan, UBSan, an escaping exception) is a bug too.
#pragma once

#include <cstddef>
#include <cstdint>

namespace liuw::fuzz {

/// Input bytes: [flags][height][width lo][width hi][point_step][row_step lo][row_step hi][stamp: 8 bytes]
/// [field count] then per field [name index][offset][datatype][count], then the point data.
/// flags: bit 0 big-endian, bit 1 uniform time if missing, bit 2 row_step = width * point_step + row_step lo.
/// Checks: every point finite, 0 <= dt <= t_end - t_start, t_start and t_end finite.
void run_pointcloud2(const uint8_t* data, size_t size);

/// Input bytes: YAML text. Checks: an accepted config passes validate_config and survives to_yaml / parse.
void run_config(const uint8_t* data, size_t size);

/// Input bytes: a ROS1 bag file without its "#ROSBAG V2.0\n" line (the harness adds it). Read by the salvage
/// reader used for bags without an index. Checks: every delivered message lies inside its chunk and is counted.
void run_bag_salvage(const uint8_t* data, size_t size);

/// Input bytes: an MCAP file. Read through the MCAP reader (chunk limit 16 MiB) and every message decoded as a
/// sensor_msgs/Imu. Checks: every delivered message lies in readable memory and the times are finite.
void run_mcap(const uint8_t* data, size_t size);

/// Input bytes: [kind][message bytes]; kind % 10 picks Imu, Odometry, TwistStamped, Range, PointStamped or
/// PointCloud2 (CDR), the same as ROS1 bytes, or Livox CustomMsg (CDR or ROS1, the built-in definition); kind >=
/// 200: [definition text]\0[message bytes] for a Livox CustomMsg decoded with that definition. Checks as for
/// run_pointcloud2 on every scan.
void run_cdr(const uint8_t* data, size_t size);

/// Input bytes: [metadata.yaml text]\0 then messages [topic % 4][u16 length][bytes] (IMU, cloud, range, odometry),
/// written into a rosbag2 folder and read back through the rosbag2 reader and the decoding source. Checks: the
/// counts of delivered structs never exceed the messages written.
void run_rosbag2(const uint8_t* data, size_t size);

}  // namespace liuw::fuzz
