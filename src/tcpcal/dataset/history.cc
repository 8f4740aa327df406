#include "tcpcal/dataset/history.h"

#include <sqlite3.h>

#include <algorithm>
#include <charconv>
#include <cstdio>

#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS records (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  time_utc TEXT NOT NULL,
  command TEXT NOT NULL,
  tool TEXT NOT NULL,
  method TEXT NOT NULL,
  tcp_x_mm REAL NOT NULL, tcp_y_mm REAL NOT NULL, tcp_z_mm REAL NOT NULL,
  sigma_x_mm REAL NOT NULL, sigma_y_mm REAL NOT NULL, sigma_z_mm REAL NOT NULL,
  deviation_x_mm REAL, deviation_y_mm REAL, deviation_z_mm REAL,
  tolerance_mm REAL,
  status TEXT NOT NULL,
  input TEXT NOT NULL,
  input_digest TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS records_tool ON records (tool, id);
)sql";

// Frees a prepared statement however the scope is left.
struct Statement {
  sqlite3_stmt* stmt = nullptr;
  ~Statement() { sqlite3_finalize(stmt); }
};

}  // namespace

std::uint64_t Fnv1a64(std::string_view bytes, std::uint64_t hash) {
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

std::string InputDigest(const std::vector<fs::path>& files) {
  std::uint64_t hash = Fnv1a64("");
  for (const fs::path& f : files) {
    if (!fs::is_regular_file(f)) continue;
    hash = Fnv1a64(ReadFileToString(f), hash);
    hash = Fnv1a64(std::string_view("\0", 1), hash);
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

std::vector<fs::path> DatasetDigestFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file()) continue;
    if (name == "dataset.json" || name == "rig.yaml" || e.path().extension() == ".csv")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

HistoryDb::HistoryDb(const fs::path& path) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path.string() + ": cannot open the history database: " + message);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    Exec("PRAGMA synchronous = FULL");
    // Readers of an existing database take no write lock: the schema is created only when
    // missing.
    std::optional<std::string> version = SchemaVersion();
    if (!version) {
      Exec("BEGIN IMMEDIATE");
      Exec(kSchema);
      Exec("INSERT OR IGNORE INTO meta (key, value) VALUES ('schema_version', '" +
           std::to_string(kHistorySchemaVersion) + "')");
      Exec("COMMIT");
      version = SchemaVersion();
      // A meta table of another layout (a database tcpcal did not write) can ignore the row.
      if (!version)
        throw InputError(path.string() +
                         ": history database: no schema version even after writing one (not a "
                         "tcpcal history database?)");
    }
    // Every older schema is read (there is one so far); a newer one came from a newer tcpcal,
    // whose rows this build could misread or, worse, write in the old layout.
    int number = 0;
    const std::string& text = *version;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), number);
    if (error != std::errc() || end != text.data() + text.size() || number < 1)
      throw InputError(path.string() + ": history schema version '" + text.substr(0, 40) +
                       "' is not a whole number >= 1 (not a tcpcal history database?)");
    if (number > kHistorySchemaVersion)
      throw InputError(path.string() + ": history schema version " + text +
                       " is newer than this build of tcpcal reads (versions 1 to " +
                       std::to_string(kHistorySchemaVersion) +
                       "): a newer tcpcal wrote it; use that version");
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

std::optional<std::string> HistoryDb::SchemaVersion() const {
  Statement s;
  if (sqlite3_prepare_v2(db_, "SELECT value FROM meta WHERE key = 'schema_version'", -1, &s.stmt,
                         nullptr) != SQLITE_OK) {
    const std::string message = sqlite3_errmsg(db_);
    if (message.find("no such table") != std::string::npos) return std::nullopt;
    throw InputError(path_.string() + ": history database: " + message);
  }
  const int rc = sqlite3_step(s.stmt);
  if (rc == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(s.stmt, 0);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  }
  if (rc == SQLITE_DONE) return std::nullopt;
  throw InputError(path_.string() + ": history database: " + sqlite3_errmsg(db_));
}

HistoryDb::~HistoryDb() { sqlite3_close(db_); }

void HistoryDb::Exec(const std::string& sql) const {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);  // no-op outside a transaction
    throw InputError(path_.string() + ": history database: " + message);
  }
}

HistoryRecord HistoryDb::Append(HistoryRecord r) {
  Exec("BEGIN IMMEDIATE");
  Statement s;
  const char* sql =
      "INSERT INTO records (time_utc, command, tool, method, tcp_x_mm, tcp_y_mm, tcp_z_mm, "
      "sigma_x_mm, sigma_y_mm, sigma_z_mm, deviation_x_mm, deviation_y_mm, deviation_z_mm, "
      "tolerance_mm, status, input, input_digest) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";
  auto fail = [&] {
    const std::string message = sqlite3_errmsg(db_);
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw InputError(path_.string() + ": cannot append to the history: " + message);
  };
  if (sqlite3_prepare_v2(db_, sql, -1, &s.stmt, nullptr) != SQLITE_OK) fail();
  int i = 1;
  for (const std::string* text : {&r.time_utc, &r.command, &r.tool, &r.method})
    sqlite3_bind_text(s.stmt, i++, text->c_str(), -1, SQLITE_TRANSIENT);
  for (int k = 0; k < 3; ++k) sqlite3_bind_double(s.stmt, i++, r.tcp_mm[k]);
  for (int k = 0; k < 3; ++k) sqlite3_bind_double(s.stmt, i++, r.tcp_sigma_mm[k]);
  for (int k = 0; k < 3; ++k) {
    if (r.deviation_mm) {
      sqlite3_bind_double(s.stmt, i++, (*r.deviation_mm)[k]);
    } else {
      sqlite3_bind_null(s.stmt, i++);
    }
  }
  if (r.tolerance_mm) {
    sqlite3_bind_double(s.stmt, i++, *r.tolerance_mm);
  } else {
    sqlite3_bind_null(s.stmt, i++);
  }
  for (const std::string* text : {&r.status, &r.input, &r.input_digest})
    sqlite3_bind_text(s.stmt, i++, text->c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(s.stmt) != SQLITE_DONE) fail();
  r.id = sqlite3_last_insert_rowid(db_);
  Exec("COMMIT");
  return r;
}

std::vector<HistoryRecord> HistoryDb::List(const std::string& tool) const {
  Statement s;
  const std::string sql =
      "SELECT id, time_utc, command, tool, method, tcp_x_mm, tcp_y_mm, tcp_z_mm, sigma_x_mm, "
      "sigma_y_mm, sigma_z_mm, deviation_x_mm, deviation_y_mm, deviation_z_mm, tolerance_mm, "
      "status, input, input_digest FROM records" +
      std::string(tool.empty() ? "" : " WHERE tool = ?") + " ORDER BY id";
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s.stmt, nullptr) != SQLITE_OK)
    throw InputError(path_.string() + ": cannot read the history: " + sqlite3_errmsg(db_));
  if (!tool.empty()) sqlite3_bind_text(s.stmt, 1, tool.c_str(), -1, SQLITE_TRANSIENT);
  auto text = [&](int column) {
    const unsigned char* t = sqlite3_column_text(s.stmt, column);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  };
  std::vector<HistoryRecord> out;
  int rc;
  while ((rc = sqlite3_step(s.stmt)) == SQLITE_ROW) {
    HistoryRecord r;
    r.id = sqlite3_column_int64(s.stmt, 0);
    r.time_utc = text(1);
    r.command = text(2);
    r.tool = text(3);
    r.method = text(4);
    for (int k = 0; k < 3; ++k) r.tcp_mm[k] = sqlite3_column_double(s.stmt, 5 + k);
    for (int k = 0; k < 3; ++k) r.tcp_sigma_mm[k] = sqlite3_column_double(s.stmt, 8 + k);
    if (sqlite3_column_type(s.stmt, 11) != SQLITE_NULL) {
      Eigen::Vector3d d;
      for (int k = 0; k < 3; ++k) d[k] = sqlite3_column_double(s.stmt, 11 + k);
      r.deviation_mm = d;
    }
    if (sqlite3_column_type(s.stmt, 14) != SQLITE_NULL)
      r.tolerance_mm = sqlite3_column_double(s.stmt, 14);
    r.status = text(15);
    r.input = text(16);
    r.input_digest = text(17);
    out.push_back(std::move(r));
  }
  if (rc != SQLITE_DONE)
    throw InputError(path_.string() + ": cannot read the history: " + sqlite3_errmsg(db_));
  return out;
}

std::string HistoryDb::IntegrityCheck() const {
  Statement s;
  if (sqlite3_prepare_v2(db_, "PRAGMA integrity_check", -1, &s.stmt, nullptr) != SQLITE_OK)
    return sqlite3_errmsg(db_);
  std::string out;
  while (sqlite3_step(s.stmt) == SQLITE_ROW) {
    if (!out.empty()) out += "; ";
    out += reinterpret_cast<const char*>(sqlite3_column_text(s.stmt, 0));
  }
  return out;
}

}  // namespace tcpcal
