// The error hierarchy of scenelab. Every fault the library detects in its input is thrown as a
// subclass of scenelab::Error whose message says what is wrong and where (file, line, field,
// node index, ...), so a caller or the CLI can report it in one line.
#pragma once

#include <stdexcept>
#include <string>

namespace scenelab {

/// Root of every error scenelab throws on purpose.
class Error : public std::runtime_error {
 public:
  /// `where` names the place of the fault (a file path, "file:line", "node 3", ...); may be empty.
  explicit Error(const std::string& message, const std::string& where = {})
      : std::runtime_error(where.empty() ? message : where + ": " + message),
        message_(message),
        where_(where) {}
  const std::string& message() const noexcept { return message_; }
  const std::string& where() const noexcept { return where_; }

 private:
  std::string message_;
  std::string where_;
};

/// A file or folder that cannot be opened, read or written.
class IoError : public Error {
  using Error::Error;
};

/// File content that does not follow its format (truncated, malformed, inconsistent).
class ParseError : public Error {
  using Error::Error;
};

/// A value outside what an API accepts (NaN scores, a negative count, mismatched sizes).
class InvalidArgument : public Error {
  using Error::Error;
};

/// A model file or weight vector that does not fit the data or this version of scenelab.
class ModelError : public Error {
  using Error::Error;
};

/// A solver that failed for reasons other than bad input (GLPK returned an error code).
class SolverError : public Error {
  using Error::Error;
};

}  // namespace scenelab
