// SPDX-License-Identifier: BSD-3-Clause
// cli_io.h - what every quad-* host tool shares at its edges: opening inputs, writing outputs,
// one-line errors and the exit-code convention (docs/tools.md).
//
//   exit 0  done
//   exit 1  bad input: a file that is missing, a directory, empty, binary, malformed, or an
//           output that cannot be written (full disk, no such directory)
//   exit 2  bad command line: unknown flag, missing argument, an option value out of range
//   exit 3  the input was read but the tool refuses the result (quad-sysid: too little
//           coherent data; quad-nmea --strict: bad sentences); only where a tool documents it
//
// Errors are thrown as cli_io::Error (carrying the exit code) and turned into exactly one line
// "quad-<job>: <reason>" on stderr by cli_io::run(). Messages quote input through excerpt(), so
// a 50 MB line or a binary file never reaches the terminal whole.
//
// Outputs are all-or-nothing: an Outputs object stages every file under a temporary name in the
// target's directory and renames them into place only in commit(), after the whole command
// succeeded. A failed command (an exception before commit) leaves no file behind and no old
// file overwritten. Device files (/dev/null, /dev/full, a FIFO) are written directly, with the
// write checked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace cli_io {

enum ExitCode : int { kOk = 0, kBadInput = 1, kCommandLine = 2, kRefused = 3 };

// A failure the tool reports as one line, with the exit code it means.
struct Error : std::runtime_error {
  Error(int exit_code, const std::string& message) : std::runtime_error(message), code(exit_code) {}
  int code;
};
// Exit 1: something wrong with an input file (or an output that cannot be written).
struct BadInput : Error {
  explicit BadInput(const std::string& message) : Error(kBadInput, message) {}
};
// Exit 2: an option value the command line got wrong (out of range, inconsistent with another).
struct CommandLineError : Error {
  explicit CommandLineError(const std::string& message) : Error(kCommandLine, message) {}
};

// ---------------------------------------------------------------------------------------------
// Messages

// `text` as a short quoted excerpt for a message: at most max_chars characters, control and
// non-ASCII bytes as \xNN, "..." and the full length when cut: 'abc...' (52428800 characters).
std::string excerpt(const std::string& text, size_t max_chars = 40);
// `message` on one line (newlines and tabs become spaces) and at most max_chars long.
std::string one_line(const std::string& message, size_t max_chars = 400);
// Prints "<tool>: <message>" as one line on stderr and returns exit_code.
int fail(const std::string& tool, int exit_code, const std::string& message);

// Parses the command line. Returns true to go on; false with *exit_code set when the tool must
// stop: 0 after --help (printed), 2 after a parse error (one line, "(see --help)").
bool parse(CLI::App& app, int argc, char** argv, const std::string& tool, int* exit_code);
// Validators for numeric options (a failure is a parse error: exit 2, "--wmin: -5 is below 0").
// Each also refuses nan and inf.
CLI::Validator finite();
CLI::Validator at_least(double min);          // >= min
CLI::Validator above(double min);             // > min
CLI::Validator within(double lo, double hi);  // lo <= x <= hi
// Runs the tool's body and turns what it throws into one line and an exit code: cli_io::Error
// its own code, CLI::ParseError 2, any other std::exception 1. Also fails (exit 1) when
// standard output could not be written (stdout to a full disk is no success).
int run(const std::string& tool, const std::function<int()>& body);
// Flushes standard output and throws BadInput if anything written to it was lost.
void check_stdout();

// ---------------------------------------------------------------------------------------------
// Inputs

struct InputOptions {
  std::string what = "file";  // in messages: "parameter file", "log", "model"
  bool allow_stdin = false;   // "-" reads standard input
  bool allow_empty = false;
  bool allow_binary = false;  // else a NUL byte in the first 8 KiB is refused
  uint64_t max_bytes = 0;     // 0: no limit; else a larger file is refused
  size_t max_line_bytes = 0;  // 0: no limit; else next_line() refuses a longer line
};

// An input file opened with clear errors, each naming the file in the user's terms:
// "x.params: no such file", "logs/: is a directory, not a log", "x.csv: the log is empty",
// "x.params: binary data (a NUL byte at offset 12), not a parameter file". Reads lines with
// line numbers for messages ("x.csv:12: ..."). Throws BadInput.
class Input {
 public:
  explicit Input(const std::string& path, const InputOptions& options = {});
  ~Input();
  Input(const Input&) = delete;
  Input& operator=(const Input&) = delete;

  const std::string& name() const { return name_; }  // the path, or "standard input"
  // The next line without its "\n" (and "\r"); false at the end. Counts line numbers.
  bool next_line(std::string* line);
  int line_number() const { return line_no_; }
  std::string where() const;  // "name:line"
  // Everything left, at most max_bytes.
  std::string read_all();
  // Up to n raw bytes into buf; 0 at the end (for byte streams like NMEA).
  size_t read(void* buf, size_t n);

 private:
  bool fill();
  void close_fd();
  std::string name_;
  InputOptions opt_;
  int fd_ = -1;
  bool own_fd_ = false;
  std::vector<char> buf_;
  size_t pos_ = 0, end_ = 0;
  uint64_t total_ = 0;
  bool eof_ = false;
  int line_no_ = 0;
};

// The whole of a text file, checked as Input checks it.
std::string read_text_file(const std::string& path, const InputOptions& options = {});

// ---------------------------------------------------------------------------------------------
// Outputs

class Outputs {
 public:
  Outputs() = default;
  ~Outputs();  // removes every staged file not committed
  Outputs(const Outputs&) = delete;
  Outputs& operator=(const Outputs&) = delete;

  // Stages `content` for `path` ("-": standard output at commit). Throws BadInput with the
  // reason (no such directory, permission denied, no space left on device).
  void add(const std::string& path, const std::string& content);
  // A temporary path next to `path` for a writer that must write a file itself (gnuplot);
  // it becomes `path` at commit. The extension is kept (x.png -> .x.png.tmp-XXXXXX.png).
  std::string stage(const std::string& path);
  // Renames every staged file into place (in the order added; a rename that fails, which takes
  // a file system gone read-only between staging and commit, stops there), writes "-" contents
  // to stdout. Throws BadInput.
  void commit();

 private:
  struct Staged {
    std::string path, temp, stdout_content;
    bool to_stdout = false, direct = false;
  };
  std::vector<Staged> staged_;
};

// One file written all-or-nothing (an Outputs with one entry, committed at once).
void write_file(const std::string& path, const std::string& content);

}  // namespace cli_io
