// The calibration history: every `calibrate --cell` and `check` appends one record
// to an SQLite database, so that a tool's drift can be followed and a quality engineer can show
// what was measured when. Format and schema: docs/formats.md "History database".
//
// Crash safety is SQLite's: each record is one INSERT inside BEGIN IMMEDIATE ... COMMIT, with
// the default rollback journal and synchronous = FULL, so a process killed at any instant
// leaves the database as it was before or after that record, never in between (the journal is
// rolled back by the next connection). The rollback journal rather than WAL keeps the history
// one file beside cell.json (WAL adds -wal and -shm files and needs shared memory, which network
// folders lack). Concurrent writers wait up to 5 s for the lock (busy timeout).
//
// The input digest identifies what was measured without storing it: FNV-1a 64 over the input
// files' bytes (InputDigest). It is a fingerprint for "same data or not", not a cryptographic
// hash.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;

namespace tcpcal {

inline constexpr int kHistorySchemaVersion = 1;

struct HistoryRecord {
  std::int64_t id = 0;   // assigned by Append
  std::string time_utc;  // ISO 8601, e.g. 2026-12-14T06:00:00Z
  std::string command;   // "calibrate" (full), "recalibrate" or "check"
  std::string tool;      // the tool's name in cell.json
  std::string method;    // "ml", "paper", "linear", "recalibration", "check"
  Eigen::Vector3d tcp_mm = Eigen::Vector3d::Zero();        // flange frame
  Eigen::Vector3d tcp_sigma_mm = Eigen::Vector3d::Zero();  // per axis (check: of the deviation)
  // Against the tool stored before (recalibrate, check); nullopt for a full calibration.
  std::optional<Eigen::Vector3d> deviation_mm;
  std::optional<double> tolerance_mm;  // check only
  std::string status;                  // "ok", "failed" (quality gate), "refused", "pass", "fail"
  std::string input;                   // dataset folder or measurement file
  std::string input_digest;            // 16 hex digits (InputDigest)
};

// FNV-1a, 64 bit, continuing from `hash` (the offset basis by default).
std::uint64_t Fnv1a64(std::string_view bytes, std::uint64_t hash = 0xcbf29ce484222325ULL);

// The digest of the given files in order (missing ones are skipped; each file's bytes are
// followed by a 0 byte so that moving bytes between files changes it); for a dataset folder
// the caller passes DatasetDigestFiles(dir). 16 lower-case hex digits.
std::string InputDigest(const std::vector<std::filesystem::path>& files);
// A dataset folder's top-level text inputs in name order: dataset.json, rig.yaml and every
// *.csv (the poses, observations); not the images.
std::vector<std::filesystem::path> DatasetDigestFiles(const std::filesystem::path& dir);

class HistoryDb {
 public:
  // Opens (creating it and its schema when missing) the database at `path`. Throws InputError
  // naming the path when it cannot be opened, is not an SQLite database, or holds another
  // schema version.
  explicit HistoryDb(const std::filesystem::path& path);
  ~HistoryDb();
  HistoryDb(const HistoryDb&) = delete;
  HistoryDb& operator=(const HistoryDb&) = delete;

  // Appends in one transaction and returns the record with its id. Throws InputError on a
  // write failure (disk full, read-only file), leaving the database unchanged.
  HistoryRecord Append(HistoryRecord record);
  // Every record in id (= time) order; only `tool`'s when non-empty.
  std::vector<HistoryRecord> List(const std::string& tool = "") const;
  // PRAGMA integrity_check's answer: "ok" for a sound database.
  std::string IntegrityCheck() const;

 private:
  void Exec(const std::string& sql) const;
  std::optional<std::string> SchemaVersion() const;  // nullopt: no schema yet
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace tcpcal
