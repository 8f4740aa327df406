// The documentation's console blocks run as a user would run them: every ```console block of
// README.md, docs/cli.md and docs/first-calibration.md, in the order of its document, its
// commands run in one scratch folder per document (paths under /tmp/ moved into it), and each
// stable line it shows must appear, in order, in what the command prints (in its stdout or its
// stderr, each in order: how a terminal interleaves the two is not reproducible). A line "..."
// stands for lines left out; "(exit status N)" is the exit status of the command before; "$ echo
// $?" prints the status of the command before it. Times of day and UTC timestamps are masked on
// both sides; everything else is a stable line.
//
// An HTML comment right before a block steers it:
//   <!-- docs-test: skip WHY -->      not run (cameras, board images: hardware the test lacks)
//   <!-- docs-test: setup COMMAND --> run COMMAND first, in the same folder (several allowed)
//   <!-- docs-test: file PATH -->     (before a block of another kind) write its text to PATH
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test_support.h"

namespace tcpcal::cli::docs_test {
namespace {

namespace fs = std::filesystem;
using namespace tcpcal::cli::testing;  // NOLINT: the shared harness

struct DocCommand {
  std::string command;
  std::vector<std::string> expected;  // the lines shown after it
  int line = 0;                       // of the "$ " line in the document
};

struct DocBlock {
  int line = 0;  // of the opening fence
  bool skip = false;
  std::vector<std::string> setup;
  std::vector<DocCommand> commands;
  // A block of another kind marked "file PATH": its text is written to PATH (a template the
  // document's later commands use); no commands.
  std::string file_path, file_contents;
};

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

std::vector<DocBlock> ConsoleBlocks(const std::string& markdown) {
  const std::vector<std::string> lines = Lines(markdown);
  std::vector<DocBlock> blocks;
  const std::regex marker("^<!-- docs-test: (skip|setup)(.*) -->$");
  const std::regex file_marker("^<!-- docs-test: file (.+) -->$");
  for (size_t i = 0; i < lines.size(); ++i) {
    std::smatch file;
    if (i > 0 && lines[i].rfind("```", 0) == 0 && lines[i] != "```" &&
        std::regex_match(lines[i - 1], file, file_marker)) {
      DocBlock block;
      block.line = static_cast<int>(i) + 1;
      block.file_path = file[1];
      for (++i; i < lines.size() && lines[i] != "```"; ++i) block.file_contents += lines[i] + "\n";
      blocks.push_back(block);
      continue;
    }
    if (lines[i] != "```console") continue;
    DocBlock block;
    block.line = static_cast<int>(i) + 1;
    for (size_t k = i; k-- > 0;) {
      std::smatch m;
      if (!std::regex_match(lines[k], m, marker)) break;
      if (m[1] == "skip") block.skip = true;
      if (m[1] == "setup") block.setup.insert(block.setup.begin(), m[2].str());
    }
    size_t j = i + 1;
    for (; j < lines.size() && lines[j] != "```"; ++j) {
      const std::string& line = lines[j];
      if (line.rfind("$ ", 0) == 0) {
        DocCommand c;
        c.line = static_cast<int>(j) + 1;
        c.command = line.substr(2);
        while (!c.command.empty() && c.command.back() == '\\' && j + 1 < lines.size()) {
          c.command.pop_back();
          c.command += " " + lines[++j];
        }
        block.commands.push_back(c);
      } else if (!block.commands.empty()) {
        block.commands.back().expected.push_back(line);
      }
    }
    blocks.push_back(block);
    i = j;
  }
  return blocks;
}

std::string ReplaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

// What changes from run to run whatever the code does: times of day and UTC timestamps.
std::string Masked(const std::string& line) {
  static const std::regex utc("[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z");
  static const std::regex clock("^[0-9]{2}:[0-9]{2}:[0-9]{2} ");
  return std::regex_replace(std::regex_replace(line, utc, "<utc>"), clock, "<time> ");
}

// A command's output, stdout and stderr apart: a terminal interleaves them by when each was
// written, which a file does not reproduce, so each documented line is looked for in both.
struct Run {
  int exit_code = 0;
  std::vector<std::string> streams[2];  // stdout, stderr
};

Run RunShell(const std::string& command, const fs::path& dir, const fs::path& bin) {
  const fs::path out = dir / ".docs-test-stdout", err = dir / ".docs-test-stderr";
  const std::string script = "cd '" + dir.string() + "' && PATH='" + bin.string() +
                             "':\"$PATH\" bash -c '" + ReplaceAll(command, "'", "'\\''") + "' > '" +
                             out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(script.c_str());
  Run r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.streams[0] = Lines(ReadAll(out));
  r.streams[1] = Lines(ReadAll(err));
  fs::remove(out);
  fs::remove(err);
  return r;
}

// Runs every console block of `doc` (relative to the source tree) and reports each drifted line.
void ExpectConsoleBlocksHold(const std::string& doc) {
  const std::string markdown = ReadAll(fs::path(TCPCAL_SOURCE_DIR) / doc);
  ASSERT_FALSE(markdown.empty()) << doc;
  const fs::path dir = ScratchDir("docs_" + fs::path(doc).stem().string());
  const fs::path bin = dir / ".bin";
  fs::create_directories(bin);
  fs::create_symlink(TCPCAL_CLI, bin / "tcpcal");
  // The README runs it as build/tcpcal, from the source tree's top.
  fs::create_directories(dir / "build");
  fs::create_symlink(TCPCAL_CLI, dir / "build" / "tcpcal");
  const std::string tmp = (dir / "tmp").string() + "/";
  fs::create_directories(tmp);
  const auto moved = [&](const std::string& s) { return ReplaceAll(s, "/tmp/", tmp); };
  int blocks_run = 0;
  for (const DocBlock& block : ConsoleBlocks(markdown)) {
    if (block.skip) continue;
    if (!block.file_path.empty()) {
      const fs::path path = fs::path(dir) / moved(block.file_path);
      fs::create_directories(path.parent_path());
      WriteAll(path, block.file_contents);
      continue;
    }
    ++blocks_run;
    for (const std::string& setup : block.setup) {
      const Run r = RunShell(moved(setup), dir, bin);
      ASSERT_EQ(r.exit_code, 0) << doc << ":" << block.line << ": setup failed: " << setup;
    }
    int previous_exit = 0;
    for (const DocCommand& c : block.commands) {
      const std::string where = doc + ":" + std::to_string(c.line) + ": $ " + c.command;
      Run r;
      if (c.command == "echo $?") {
        r.streams[0] = {std::to_string(previous_exit)};
      } else {
        r = RunShell(moved(c.command), dir, bin);
      }
      int expected_exit = 0;
      const std::regex exit_line("^\\(exit status ([0-9]+)\\)$");
      for (const std::string& raw : c.expected) {
        std::smatch m;
        if (std::regex_match(raw, m, exit_line)) expected_exit = std::stoi(m[1]);
      }
      size_t next[2] = {0, 0};
      for (const std::string& raw : c.expected) {
        if (raw == "..." || raw.empty() || std::regex_match(raw, exit_line)) continue;
        const std::string want = Masked(moved(raw));
        bool found = false;
        for (int k = 0; k < 2 && !found; ++k) {
          const std::vector<std::string>& lines = r.streams[k];
          size_t i = next[k];
          while (i < lines.size() && Masked(lines[i]) != want) ++i;
          if (i < lines.size()) found = true, next[k] = i + 1;
        }
        if (!found) {
          std::string got;
          for (const auto& stream : r.streams)
            for (const std::string& l : stream) got += "    " + l + "\n";
          ADD_FAILURE() << where << "\n  the documented line\n    " << raw
                        << "\n  is not in the output (in order; stdout, then stderr):\n"
                        << got;
          break;
        }
      }
      // A command followed by "$ echo $?" shows its status there.
      const bool status_shown_next = &c != &block.commands.back() && (&c + 1)->command == "echo $?";
      if (!status_shown_next && c.command != "echo $?") {
        EXPECT_EQ(r.exit_code, expected_exit) << where;
      }
      previous_exit = r.exit_code;
    }
  }
  EXPECT_GT(blocks_run, 0) << doc << " has no console block to run";
}

TEST(DocsConsoleBlocks, Readme) { ExpectConsoleBlocksHold("README.md"); }
TEST(DocsConsoleBlocks, CliReference) { ExpectConsoleBlocksHold("docs/cli.md"); }
TEST(DocsConsoleBlocks, FirstCalibrationGuide) {
  ExpectConsoleBlocksHold("docs/first-calibration.md");
}

// The parser itself: a drifted line is found, "..." and masked times are not drift.
TEST(DocsConsoleBlocks, ParserReadsCommandsOutputsAndMarkers) {
  const std::vector<DocBlock> blocks = ConsoleBlocks(
      "text\n<!-- docs-test: skip needs cameras -->\n```console\n$ tcpcal capture --list\nx\n```\n"
      "<!-- docs-test: setup touch a -->\n```console\n$ tcpcal a \\\n  --b\nline 1\n...\n"
      "(exit status 2)\n$ echo $?\n2\n```\n");
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_TRUE(blocks[0].skip);
  EXPECT_FALSE(blocks[1].skip);
  ASSERT_EQ(blocks[1].setup.size(), 1u);
  EXPECT_EQ(blocks[1].setup[0], " touch a");
  ASSERT_EQ(blocks[1].commands.size(), 2u);
  EXPECT_EQ(blocks[1].commands[0].command, "tcpcal a    --b");
  EXPECT_EQ(blocks[1].commands[0].expected.size(), 3u);
  EXPECT_EQ(Masked("19:38:18 pose 1 at 2026-12-14T06:08:01Z"), "<time> pose 1 at <utc>");
  const std::vector<DocBlock> file =
      ConsoleBlocks("<!-- docs-test: file /tmp/a/b.json -->\n```json\n{\"k\": 1}\n```\n");
  ASSERT_EQ(file.size(), 1u);
  EXPECT_EQ(file[0].file_path, "/tmp/a/b.json");
  EXPECT_EQ(file[0].file_contents, "{\"k\": 1}\n");
}

}  // namespace
}  // namespace tcpcal::cli::docs_test
