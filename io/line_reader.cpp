#include "io/line_reader.hpp"

#include "io/input_error.hpp"

namespace quadtune {

namespace {

// A UTF-8 byte-order mark opening a file (Excel's "CSV UTF-8", Windows editors) is not text: dropped, so
// that the first header or parameter name is what the user sees.
bool WithoutByteOrderMark(std::string& line, int line_number, bool read) {
  if (line_number == 1 && line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);
  return read;
}

}  // namespace

bool GetLine(std::istream& in, std::string& line, const std::filesystem::path& file, int line_number,
             std::size_t max_bytes) {
  line.clear();
  const std::istream::sentry ready(in, true);  // true: no whitespace skipped
  if (!ready) return false;
  std::streambuf& buffer = *in.rdbuf();
  for (;;) {
    const std::streambuf::int_type c = buffer.sbumpc();
    if (std::streambuf::traits_type::eq_int_type(c, std::streambuf::traits_type::eof())) {
      // As std::getline: eof, and failure only when nothing at all was read.
      in.setstate(line.empty() ? std::ios::eofbit | std::ios::failbit : std::ios::eofbit);
      return WithoutByteOrderMark(line, line_number, !line.empty());
    }
    if (c == '\n') return WithoutByteOrderMark(line, line_number, true);
    if (line.size() >= max_bytes) {
      const std::string limit = max_bytes % (std::size_t{1} << 20) == 0
                                    ? std::to_string(max_bytes >> 20) + " MiB"
                                    : std::to_string(max_bytes) + " bytes";
      throw MakeInputError(file, line_number, "", "a line of at most " + limit,
                           "a longer one (binary data, or a file without line breaks?)");
    }
    line.push_back(std::streambuf::traits_type::to_char_type(c));
  }
}

}  // namespace quadtune
