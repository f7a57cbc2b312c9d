#pragma once
// What every parser's fuzz target checks (issue 18): whatever the bytes, the parser either
// accepts them or refuses them with the error type for bad input (InputError), and its message
// stays short (it never echoes a whole value). Anything else — another exception, a crash, a hang,
// memory beyond the per-input limit — is a finding. libFuzzer supplies the bytes
// (scripts/fuzz.sh runs every target on the seed corpus with time and memory limits).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "ferro/model/input_error.hpp"

namespace ferro::fuzz {

/// Longest message a refusal may have: file, key and a value cut at 80 characters fit easily.
constexpr std::size_t kMaxMessageBytes = 2000;

inline void checkMessage(const char* what) {
  if (std::strlen(what) > kMaxMessageBytes) {
    std::fprintf(stderr, "refusal of %zu bytes: %.200s...\n", std::strlen(what), what);
    std::abort();
  }
}

/// Runs `parse(text)`; an InputError (ConfigError among them: exit 2 in `ferro`) is a refusal,
/// everything else propagates to libFuzzer as a crash. A std::invalid_argument escaping a
/// parser is a finding too: it is a library's precondition the parser failed to check first.
template <typename Parse>
int parseOrRefuse(const std::uint8_t* data, std::size_t size, Parse parse) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    parse(text);
  } catch (const InputError& e) {
    checkMessage(e.what());
  }
  return 0;
}

}  // namespace ferro::fuzz
