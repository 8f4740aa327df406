#include "tcpcal/dataset/history.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "tcpcal/util/input_error.h"

namespace tcpcal {
namespace {

namespace fs = std::filesystem;

fs::path TempDb(const std::string& name) {
  const fs::path path =
      fs::path(testing::TempDir()) / ("history_test_" + name + std::to_string(::getpid()) + ".db");
  fs::remove(path);
  fs::remove(path.string() + "-journal");
  return path;
}

// Record i carries i in every numeric field, so a torn row would show.
HistoryRecord Numbered(int i) {
  HistoryRecord r;
  r.time_utc = "2026-12-14T06:00:00Z";
  r.command = i % 2 ? "check" : "recalibrate";
  r.tool = i % 3 ? "torch-1" : "torch-2";
  r.method = "check";
  r.tcp_mm = Eigen::Vector3d(i, i + 0.25, i + 0.5);
  r.tcp_sigma_mm = Eigen::Vector3d::Constant(i * 1e-3);
  if (i % 2) {
    r.deviation_mm = Eigen::Vector3d::Constant(-i);
    r.tolerance_mm = 0.1;
  }
  r.status = "pass";
  r.input = "run-" + std::to_string(i);
  r.input_digest = "0123456789abcdef";
  return r;
}

void ExpectConsistent(const HistoryRecord& r) {
  const int i = static_cast<int>(r.tcp_mm.x());
  EXPECT_EQ(r.tcp_mm, Numbered(i).tcp_mm) << r.id;
  EXPECT_EQ(r.tcp_sigma_mm, Numbered(i).tcp_sigma_mm) << r.id;
  EXPECT_EQ(r.deviation_mm.has_value(), i % 2 == 1) << r.id;
  EXPECT_EQ(r.input, "run-" + std::to_string(i)) << r.id;
  EXPECT_EQ(r.tool, Numbered(i).tool) << r.id;
}

TEST(History, AppendsAndListsByTool) {
  const fs::path path = TempDb("list");
  {
    HistoryDb db(path);
    for (int i = 1; i <= 6; ++i) EXPECT_EQ(db.Append(Numbered(i)).id, i);
  }
  HistoryDb db(path);  // reopened: the schema is there
  const std::vector<HistoryRecord> all = db.List();
  ASSERT_EQ(all.size(), 6u);
  for (const HistoryRecord& r : all) ExpectConsistent(r);
  EXPECT_EQ(all[0].deviation_mm.has_value(), true);
  EXPECT_EQ(*all[0].tolerance_mm, 0.1);
  EXPECT_EQ(all[1].tolerance_mm.has_value(), false);
  EXPECT_EQ(db.List("torch-2").size(), 2u);  // records 3 and 6
  EXPECT_EQ(db.List("nobody").size(), 0u);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
  fs::remove(path);
}

TEST(History, DigestIsFnv1a64AndSeesEveryByte) {
  // Published FNV-1a 64 test vectors.
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ULL);
  const fs::path dir = fs::path(testing::TempDir()) / ("digest" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "poses.csv") << "id,x\n1,2\n";
  std::ofstream(dir / "rig.yaml") << "%YAML:1.0\n";
  std::ofstream(dir / "notes.txt") << "not an input";
  const std::vector<fs::path> files = DatasetDigestFiles(dir);
  ASSERT_EQ(files.size(), 2u);
  const std::string digest = InputDigest(files);
  EXPECT_EQ(digest.size(), 16u);
  std::ofstream(dir / "poses.csv") << "id,x\n1,3\n";
  EXPECT_NE(InputDigest(files), digest);
  fs::remove_all(dir);
}

TEST(History, NotADatabaseIsInputErrorNamingThePath) {
  const fs::path path = TempDb("garbage");
  std::ofstream(path) << std::string(4096, 'x');
  try {
    HistoryDb db(path);
    ADD_FAILURE() << "opened";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(path.string()));
  }
  EXPECT_THROW(HistoryDb("/nonexistent/folder/history.db"), InputError);
  fs::remove(path);
}

void SetSchemaVersion(const fs::path& path, const std::string& version) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const std::string sql = "UPDATE meta SET value = '" + version + "' WHERE key = 'schema_version'";
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
}

std::string OpenError(const fs::path& path) {
  try {
    HistoryDb db(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(History, AMetaTableThatRefusesTheVersionRowIsInputError) {
  // Found by fuzz_history_db: a database whose meta table ignores the schema_version row
  // (here a CHECK constraint) left the version unread, and the reader used it regardless.
  const fs::path path = TempDb("meta_layout");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL, "
                         "CHECK (key <> 'schema_version'))",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  EXPECT_THAT(OpenError(path), ::testing::HasSubstr("no schema version even after writing one"));
  fs::remove(path);
}

TEST(History, NewerSchemaIsRefusedOlderIsRead) {
  const fs::path path = TempDb("version");
  {
    HistoryDb db(path);
    db.Append(Numbered(1));
  }
  // Version 1 is what every tcpcal so far wrote: read with its records.
  EXPECT_EQ(HistoryDb(path).List("").size(), 1u);
  SetSchemaVersion(path, "99");
  EXPECT_EQ(OpenError(path), path.string() +
                                 ": history schema version 99 is newer than this build of tcpcal "
                                 "reads (versions 1 to 1): a newer tcpcal wrote it; use that "
                                 "version");
  SetSchemaVersion(path, "one");
  EXPECT_THAT(OpenError(path), ::testing::HasSubstr("schema version 'one' is not a whole number"));
  fs::remove(path);
}

// Kills the child however the test leaves its scope, so a failed assertion never leaves a
// writer running.
struct ChildGuard {
  pid_t pid = -1;
  ~ChildGuard() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

// A writer killed with SIGKILL at an arbitrary instant (inside or between transactions, three
// times) leaves a database that opens, passes PRAGMA integrity_check, holds only whole records
// and takes new ones. The child reports each commit through a pipe, so the parent does not
// touch the database while the child writes.
TEST(History, KilledWriterLeavesAReadableDatabase) {
  const fs::path path = TempDb("killed");
  { HistoryDb create(path); }
  size_t total = 0;
  int hot_journals = 0;
  for (int round = 0; round < 3; ++round) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    ChildGuard child;
    child.pid = fork();
    ASSERT_GE(child.pid, 0);
    if (child.pid == 0) {
      // The child appends until it is killed; it never returns into the test framework.
      close(fds[0]);
      try {
        HistoryDb db(path);
        for (int i = 1;; ++i) {
          db.Append(Numbered(1000 * (round + 1) + i));
          if (write(fds[1], "r", 1) != 1) break;
        }
      } catch (...) {
      }
      _exit(3);
    }
    close(fds[1]);
    // 20 commits, then a round-dependent pause so the kill lands at different instants.
    char c;
    int committed = 0;
    while (committed < 20 && read(fds[0], &c, 1) == 1) ++committed;
    ASSERT_EQ(committed, 20) << "the writer stopped by itself";
    usleep(300 * round);
    ASSERT_EQ(kill(child.pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child.pid, &status, 0), child.pid);
    child.pid = -1;
    close(fds[0]);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer stopped by itself: status " << status;
    // A journal left behind means the kill landed inside a transaction (a hot journal, rolled
    // back by the next open).
    hot_journals += fs::exists(path.string() + "-journal");
    HistoryDb db(path);
    EXPECT_EQ(db.IntegrityCheck(), "ok");
    const std::vector<HistoryRecord> records = db.List();
    EXPECT_GE(records.size(), total + 20);
    for (const HistoryRecord& r : records) ExpectConsistent(r);
    total = records.size();
  }
  std::printf("kills inside a transaction: %d of 3\n", hot_journals);
  HistoryDb db(path);
  EXPECT_GT(db.Append(Numbered(7)).id, static_cast<std::int64_t>(total));
  EXPECT_EQ(db.List().size(), total + 1);
  fs::remove(path);
  fs::remove(path.string() + "-journal");
}

}  // namespace
}  // namespace tcpcal
