// SPDX-License-Identifier: BSD-3-Clause
#include "cli_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace cli_io {
namespace {

constexpr size_t kChunk = 64 * 1024;
constexpr size_t kSniffBytes = 8 * 1024;

std::string reason(int err) { return std::strerror(err); }

std::string size_text(uint64_t n) {
  // One size figure: < 48 bytes.
  char buf[48];
  if (n >= (1u << 20)) {
    (void)std::snprintf(buf, sizeof buf, "%.0f MiB", (double)n / (1u << 20));
  } else if (n >= 10 * 1024) {
    (void)std::snprintf(buf, sizeof buf, "%.0f KiB", (double)n / 1024);
  } else {
    (void)std::snprintf(buf, sizeof buf, "%llu bytes", (unsigned long long)n);
  }
  return buf;
}

// Every byte of `data` written to fd, or errno.
bool write_all(int fd, const char* data, size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= (size_t)w;
  }
  return true;
}

std::string dir_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string extension_of(const std::string& base) {
  const size_t dot = base.rfind('.');
  return dot == std::string::npos || dot == 0 ? std::string() : base.substr(dot);
}

// A target that is not a regular file (a device, a FIFO): written in place, never replaced.
bool is_special(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

void check_target(const std::string& path) {
  if (path.empty()) throw BadInput("an output file name is empty");
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw BadInput("cannot write " + path + ": it is a directory");
  }
  const std::string dir = dir_of(path);
  if (::stat(dir.c_str(), &st) != 0) throw BadInput("cannot write " + path + ": no directory " + dir);
  if (!S_ISDIR(st.st_mode)) throw BadInput("cannot write " + path + ": " + dir + " is not a directory");
}

// A new empty file next to `path` (same file system, so rename is atomic), with the permissions
// a plain create would give.
std::string make_temp(const std::string& path, int* fd_out) {
  const std::string base = base_of(path);
  const std::string ext = extension_of(base);
  std::string tmpl = dir_of(path) + "/." + base + ".tmp-XXXXXX" + ext;
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemps(name.data(), (int)ext.size());
  if (fd < 0) throw BadInput("cannot write " + path + ": " + reason(errno));
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  *fd_out = fd;
  return std::string(name.data());
}

// "a log", "an NMEA stream", "an AVR ELF image": an initial capital of an acronym is spelled
// out, and those letters begin with a vowel sound.
std::string a(const std::string& noun) {
  if (noun.empty()) return "a";
  const char c = noun[0];
  const bool acronym = noun.size() > 1 && std::isupper((unsigned char)c) && std::isupper((unsigned char)noun[1]);
  const bool vowel = acronym ? std::string("AEFHILMNORSX").find(c) != std::string::npos
                             : std::string("aeiouAEIOU").find(c) != std::string::npos;
  return (vowel ? "an " : "a ") + noun;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Messages

std::string excerpt(const std::string& text, size_t max_chars) {
  std::string out = "'";
  size_t shown = 0;
  for (size_t i = 0; i < text.size() && shown < max_chars; ++i, ++shown) {
    const unsigned char c = (unsigned char)text[i];
    if (c >= 0x20 && c < 0x7f && c != '\'') {
      out.push_back((char)c);
    } else {
      // "\\xhh": 4 characters.
      char esc[8];
      (void)std::snprintf(esc, sizeof esc, "\\x%02x", c);
      out += esc;
    }
  }
  out += "'";
  if (text.size() > max_chars) {
    out.insert(out.size() - 1, "...");
    out += " (" + std::to_string(text.size()) + " characters)";
  }
  return out;
}

std::string one_line(const std::string& message, size_t max_chars) {
  std::string out;
  for (char c : message) {
    if (out.size() >= max_chars) {
      out += "...";
      break;
    }
    out.push_back(c == '\n' || c == '\r' || c == '\t' ? ' ' : c);
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

int fail(const std::string& tool, int exit_code, const std::string& message) {
  std::cout.flush();
  std::cerr << tool << ": " << one_line(message) << std::endl;
  return exit_code;
}

bool parse(CLI::App& app, int argc, char** argv, const std::string& tool, int* exit_code) {
  try {
    app.parse(argc, argv);
    return true;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help, --help-all
      *exit_code = app.exit(e);
      return false;
    }
    *exit_code = fail(tool, kCommandLine, std::string(e.what()) + " (see --help)");
    return false;
  }
}

namespace {

std::string number_text(double v) {
  // One number in %g: at most 13 characters.
  char buf[32];
  (void)std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

CLI::Validator numeric(const std::string& description,
                       const std::function<std::string(double, const std::string&)>& check) {
  return CLI::Validator(
      [check](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0') return excerpt(text, 20) + " is not a number";
        if (!std::isfinite(v)) return excerpt(text, 20) + " is not a finite number";
        return check(v, text);
      },
      description);
}

}  // namespace

CLI::Validator finite() {
  return numeric("FINITE", [](double, const std::string&) { return std::string(); });
}

CLI::Validator at_least(double min) {
  return numeric(">= " + number_text(min), [min](double v, const std::string& t) {
    return v >= min ? std::string() : t + " is below " + number_text(min);
  });
}

CLI::Validator above(double min) {
  return numeric("> " + number_text(min), [min](double v, const std::string& t) {
    return v > min ? std::string() : t + " must be above " + number_text(min);
  });
}

CLI::Validator within(double lo, double hi) {
  return numeric("in [" + number_text(lo) + ", " + number_text(hi) + "]", [lo, hi](double v, const std::string& t) {
    return v >= lo && v <= hi ? std::string() : t + " is outside [" + number_text(lo) + ", " + number_text(hi) + "]";
  });
}

void check_stdout() {
  std::cout.flush();
  const bool lost = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout);
  if (lost) {
    std::cout.clear();
    throw BadInput("cannot write standard output: " + reason(errno ? errno : EIO));
  }
}

int run(const std::string& tool, const std::function<int()>& body) {
  try {
    const int code = body();
    check_stdout();
    return code;
  } catch (const Error& e) {
    return fail(tool, e.code, e.what());
  } catch (const CLI::ParseError& e) {
    return fail(tool, kCommandLine, e.what());
  } catch (const std::bad_alloc&) {
    return fail(tool, kBadInput, "out of memory (is an input far larger than it should be?)");
  } catch (const std::exception& e) {
    return fail(tool, kBadInput, e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Inputs

Input::Input(const std::string& path, const InputOptions& options) : name_(path), opt_(options) {
  if (path.empty()) throw BadInput("the " + opt_.what + " name is empty");
  if (path == "-" && opt_.allow_stdin) {
    name_ = "standard input";
    fd_ = 0;
  } else {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) {
      const int err = errno;
      if (err == ENOENT) throw BadInput(path + ": no such " + opt_.what);
      throw BadInput(path + ": cannot open the " + opt_.what + " (" + reason(err) + ")");
    }
    own_fd_ = true;
  }
  struct stat st;
  if (::fstat(fd_, &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      close_fd();
      throw BadInput(path + ": is a directory, not " + a(opt_.what));
    }
    if (S_ISREG(st.st_mode)) {
      if (st.st_size == 0 && !opt_.allow_empty) {
        close_fd();
        throw BadInput(path + ": the " + opt_.what + " is empty");
      }
      if (opt_.max_bytes && (uint64_t)st.st_size > opt_.max_bytes) {
        close_fd();
        throw BadInput(path + ": " + size_text((uint64_t)st.st_size) + " is too large for " + a(opt_.what) +
                       " (at most " + size_text(opt_.max_bytes) + ")");
      }
    }
  }
  buf_.resize(kChunk);
  // The first chunk decides empty (a pipe has no size) and binary.
  try {
    fill();
  } catch (...) {
    close_fd();  // no destructor runs for a constructor that throws
    throw;
  }
  if (end_ == 0 && !opt_.allow_empty) {
    close_fd();
    throw BadInput(name_ + ": the " + opt_.what + " is empty");
  }
  if (!opt_.allow_binary) {
    const size_t n = std::min(end_, kSniffBytes);
    const void* nul = std::memchr(buf_.data(), '\0', n);
    if (nul) {
      const size_t at = (size_t)((const char*)nul - buf_.data());
      close_fd();
      throw BadInput(name_ + ": binary data (a NUL byte at offset " + std::to_string(at) + "), not " + a(opt_.what));
    }
  }
}

Input::~Input() { close_fd(); }

void Input::close_fd() {
  if (own_fd_ && fd_ >= 0) ::close(fd_);
  fd_ = -1;
  own_fd_ = false;
}

// Appends what the next read gives to the buffer (compacting it first); false at the end.
bool Input::fill() {
  if (eof_) return false;
  if (pos_ > 0) {
    std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
  }
  if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);
  ssize_t got;
  do {
    got = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
  } while (got < 0 && errno == EINTR);
  if (got < 0) {
    const int err = errno;
    eof_ = true;
    if (err == EISDIR) throw BadInput(name_ + ": is a directory, not " + a(opt_.what));
    throw BadInput(name_ + ": cannot read the " + opt_.what + " (" + reason(err) + ")");
  }
  if (got == 0) {
    eof_ = true;
    return false;
  }
  total_ += (uint64_t)got;
  if (opt_.max_bytes && total_ > opt_.max_bytes) {
    eof_ = true;
    throw BadInput(name_ + ": more than " + size_text(opt_.max_bytes) + ", too large for " + a(opt_.what));
  }
  end_ += (size_t)got;
  return true;
}

bool Input::next_line(std::string* line) {
  size_t scanned = pos_;
  for (;;) {
    const void* nl = std::memchr(buf_.data() + scanned, '\n', end_ - scanned);
    if (nl) {
      const size_t at = (size_t)((const char*)nl - buf_.data());
      line->assign(buf_.data() + pos_, at - pos_);
      pos_ = at + 1;
      break;
    }
    if (opt_.max_line_bytes && end_ - pos_ > opt_.max_line_bytes) {
      throw BadInput(name_ + ":" + std::to_string(line_no_ + 1) + ": a line longer than " +
                     size_text(opt_.max_line_bytes) + " (" + excerpt(std::string(buf_.data() + pos_, 20), 20) +
                     "...): not " + a(opt_.what));
    }
    const size_t had = end_ - pos_;
    if (!fill()) {
      if (end_ == pos_) return false;
      line->assign(buf_.data() + pos_, end_ - pos_);  // a last line without "\n"
      pos_ = end_;
      break;
    }
    scanned = pos_ + had;
  }
  ++line_no_;
  if (!line->empty() && line->back() == '\r') line->pop_back();
  if (opt_.max_line_bytes && line->size() > opt_.max_line_bytes) {
    throw BadInput(where() + ": a line of " + std::to_string(line->size()) + " characters (" + excerpt(*line, 20) +
                   "), at most " + std::to_string(opt_.max_line_bytes) + " expected in " + a(opt_.what));
  }
  if (!opt_.allow_binary && line->find('\0') != std::string::npos) {
    throw BadInput(where() + ": binary data (a NUL byte), not " + a(opt_.what));
  }
  return true;
}

std::string Input::where() const { return name_ + ":" + std::to_string(line_no_); }

std::string Input::read_all() {
  while (fill()) {
  }
  std::string out(buf_.data() + pos_, end_ - pos_);
  pos_ = end_;
  if (!opt_.allow_binary && out.find('\0') != std::string::npos) {
    throw BadInput(name_ + ": binary data (a NUL byte at offset " + std::to_string(out.find('\0')) + "), not " +
                   a(opt_.what));
  }
  return out;
}

size_t Input::read(void* buf, size_t n) {
  if (pos_ == end_ && !fill()) return 0;
  const size_t k = std::min(n, end_ - pos_);
  std::memcpy(buf, buf_.data() + pos_, k);
  pos_ += k;
  return k;
}

std::string read_text_file(const std::string& path, const InputOptions& options) {
  Input in(path, options);
  return in.read_all();
}

// ---------------------------------------------------------------------------------------------
// Outputs

Outputs::~Outputs() {
  for (const Staged& s : staged_) {
    if (!s.temp.empty()) ::unlink(s.temp.c_str());
  }
}

void Outputs::add(const std::string& path, const std::string& content) {
  if (path == "-") {
    Staged s;
    s.path = path;
    s.to_stdout = true;
    s.stdout_content = content;
    staged_.push_back(s);
    return;
  }
  const std::string temp = stage(path);
  Staged& s = staged_.back();
  const int fd = ::open(temp.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) throw BadInput("cannot write " + path + ": " + reason(errno));
  const bool ok = write_all(fd, content.data(), content.size());
  const int err = errno;
  if (::close(fd) != 0 || !ok) throw BadInput("cannot write " + s.path + ": " + reason(ok ? errno : err));
}

std::string Outputs::stage(const std::string& path) {
  Staged s;
  s.path = path;
  int fd = -1;
  if (is_special(path)) {
    // Written in place at commit: a device must not be replaced by a rename.
    s.direct = true;
    const char* tmpdir = std::getenv("TMPDIR");
    s.temp = make_temp(std::string(tmpdir && *tmpdir ? tmpdir : "/tmp") + "/" + base_of(path), &fd);
  } else {
    check_target(path);
    s.temp = make_temp(path, &fd);
  }
  ::close(fd);
  staged_.push_back(s);
  return s.temp;
}

void Outputs::commit() {
  for (Staged& s : staged_) {
    if (s.to_stdout) {
      std::cout << s.stdout_content;
      check_stdout();
      continue;
    }
    if (s.direct) {
      const std::string content = read_text_file(s.temp, InputOptions{"staged output", false, true, true, 0, 0});
      const int fd = ::open(s.path.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd < 0) throw BadInput("cannot write " + s.path + ": " + reason(errno));
      const bool ok = write_all(fd, content.data(), content.size());
      const int err = errno;
      if (::close(fd) != 0 || !ok) throw BadInput("cannot write " + s.path + ": " + reason(ok ? errno : err));
      ::unlink(s.temp.c_str());
      s.temp.clear();
      continue;
    }
    if (::rename(s.temp.c_str(), s.path.c_str()) != 0) {
      throw BadInput("cannot write " + s.path + ": " + reason(errno));
    }
    s.temp.clear();
  }
  staged_.clear();
}

void write_file(const std::string& path, const std::string& content) {
  Outputs out;
  out.add(path, content);
  out.commit();
}

}  // namespace cli_io
