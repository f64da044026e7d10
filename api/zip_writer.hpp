#pragma once
// Writes a zip archive in memory: what the simulator and the tests hand over as a Sensor Logger
// export, and the Shapefile export's bundle. libzip writes it (ZIP64 where an archive needs it);
// every entry dates from 1980-01-01 00:00 and is a regular rw-r--r-- file, so the same entries
// give the same bytes.
#include <string>
#include <string_view>
#include <vector>

namespace traverse::api {

class ZipWriter {
 public:
  enum class Method { stored, deflate };

  // Adds a file; `name` is '/'-separated UTF-8 ("walk/Accelerometer.csv"), at most 65535 bytes
  // (std::length_error) and not added before (std::invalid_argument).
  void add(std::string_view name, std::string_view data, Method method = Method::deflate);

  // The archive: the entries added so far, the central directory and its end record. Throws
  // std::runtime_error with libzip's reason when it cannot be written.
  std::string finish() const;

 private:
  struct Entry {  // kept until finish() hands them to libzip, which compresses as it writes
    std::string name, data;
    Method method;
  };
  std::vector<Entry> entries_;
};

}  // namespace traverse::api
