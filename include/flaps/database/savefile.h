// Portable savefiles (decisions.md "Database and files"; manual 10.19-10.20).
//
// Layout (XDR, big-endian): magic "FLAPSSF\0" (8 bytes), format version
// (uint32), record count (uint64), then one record per object:
//   kind (string), matrix id text (string), payload (opaque), then the CRC-32
//   (uint32) of the record's encoded kind, id and payload, so that damage to
//   the id or kind is detected as surely as damage to the data.
// A savefile is written to "<name>.tmp<pid>" and renamed over the final name,
// so a crash never leaves a half-written file under the real name. Reading
// checks the magic, version, every length and every checksum, and reports the
// file and the record number on any fault.
#pragma once

#include <string>
#include <vector>

#include "flaps/database/database.h"

namespace flaps::db {

constexpr uint32_t kSavefileVersion = 1;

// Writes `entries` to `path` atomically. Throws flaps::Error on I/O failure
// (the previous file, if any, is left untouched).
void writeSavefile(const std::string& path, const std::vector<Entry>& entries);
// Reads every record of a savefile. Throws flaps::Error naming the file and record.
std::vector<Entry> readSavefile(const std::string& path);
// The same from bytes in memory; `name` stands for the file in messages
// (used by the fuzz target and by tests that damage files byte by byte).
std::vector<Entry> readSavefileData(const uint8_t* data, size_t n, const std::string& name);
// Lists ids and kinds without decoding payloads (apex catalog FILE).
std::vector<std::pair<std::string, std::string>> catalogSavefile(const std::string& path);

}  // namespace flaps::db
