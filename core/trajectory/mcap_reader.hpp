#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace navcal::core {

/// One MCAP channel with its schema's name and encoding.
struct McapChannel {
  std::uint16_t id = 0;
  std::string topic;
  std::string message_encoding;  ///< "cdr" for ROS 2
  std::string schema_name;       ///< e.g. "nav_msgs/msg/Odometry"; empty without a schema
  std::string schema_encoding;   ///< "ros2msg" for ROS 2
  std::map<std::string, std::string> metadata;
};

/// One message, in file order.
struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint64_t log_time_ns = 0;
  std::string data;
  std::size_t number = 0;  ///< 1-based position among all messages of the file (for messages)
};

/// Everything navcal needs of an MCAP file.
struct McapContents {
  std::map<std::uint16_t, McapChannel> channels;
  std::vector<McapMessage> messages;
};

/// Reads an MCAP file (mcap.dev/spec) linearly: Schema, Channel and Message records in the data
/// section and inside chunks (uncompressed, zstd or lz4; the CRC checked when set); other
/// records skipped. A truncated file, a record running past its end, a chunk that does not
/// decompress or a missing footer throws InputError naming `source` and the byte offset.
McapContents ParseMcap(const std::string& bytes, const std::string& source);

}  // namespace navcal::core
