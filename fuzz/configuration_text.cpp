// libFuzzer target: the reference text configuration reader (read_text_configuration) and the
// check every configuration gets before a run. Errors are std::runtime_error naming the line;
// anything else is a defect.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "lfdem/configuration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const lfdem::Configuration c = lfdem::read_text_configuration(in);
    (void)lfdem::check_configuration(c);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
