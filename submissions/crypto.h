// The libsodium helpers of submissions/ and server/: one initialisation, SHA-256 digests,
// random tokens and constant-time comparison.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace rio10 {

// Initialises libsodium once (thread-safe); throws std::runtime_error if it cannot.
void EnsureSodium();
// Lower-case hex SHA-256 (crypto_hash_sha256).
std::string Sha256Hex(std::string_view bytes);
// `bytes` random bytes (randombytes_buf) as lower-case hex.
std::string RandomHexToken(std::size_t bytes);
// Constant-time comparison of two secrets; an empty one never matches.
bool SecretsEqual(std::string_view a, std::string_view b);

}  // namespace rio10
