// SHA-256 digests as lowercase hex strings (OpenSSL libcrypto), used for parameter and artifact
// hashes.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace fragsim::io {

/// Incremental SHA-256. `update` any number of times, then `hex_digest` once.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(Sha256&&) noexcept;
  Sha256& operator=(Sha256&&) noexcept;

  void update(std::span<const std::byte> bytes);
  void update(std::string_view text);
  /// Finishes the digest; the object cannot be updated afterwards.
  [[nodiscard]] std::string hex_digest();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

/// SHA-256 of `text` as 64 lowercase hex digits.
[[nodiscard]] std::string sha256_hex(std::string_view text);

/// True if `text` looks like a SHA-256 hex digest (64 lowercase hex digits).
[[nodiscard]] bool is_sha256_hex(std::string_view text);

}  // namespace fragsim::io
