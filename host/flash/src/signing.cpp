// SPDX-License-Identifier: Apache-2.0
// Ed25519 keys, key files and trust (glasses/flash/signing.hpp), libsodium.
#include "glasses/flash/signing.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "builtin_key.hpp"

namespace glasses::flash {

namespace {

constexpr const char* kSecretTag = "glasses-flash-secret-key-v1";
constexpr const char* kPublicTag = "glasses-flash-public-key-v1";

template <std::size_t N>
std::array<std::uint8_t, N> parse_hex(const std::string& text, const std::string& what) {
  std::array<std::uint8_t, N> out{};
  std::size_t len = 0;
  if (text.size() != 2 * N ||
      sodium_hex2bin(out.data(), N, text.c_str(), text.size(), nullptr, &len, nullptr) != 0 ||
      len != N)
    throw FlashError(what + ": expected " + std::to_string(2 * N) + " hex digits");
  return out;
}

std::string trim(std::string s) {
  while (!s.empty() &&
         (s.back() == '\n' || s.back() == '\r' || s.back() == ' ' || s.back() == '\t'))
    s.pop_back();
  return s;
}

std::string read_text(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) throw FlashError(std::string("cannot open ") + what + " " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_new_file(const std::string& path, const std::string& text, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) {
    if (errno == EEXIST) throw FlashError(path + " exists: keygen never overwrites a key");
    throw FlashError("cannot create " + path + ": " + std::strerror(errno));
  }
  const bool ok = ::fchmod(fd, mode) == 0 &&
                  ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                  ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) {
    ::unlink(path.c_str());
    throw FlashError("cannot write " + path);
  }
}

}  // namespace

SigningKey::~SigningKey() {
  sodium_memzero(secret.data(), secret.size());
}

void init_sodium() {
  static const int status = sodium_init();
  if (status < 0) throw FlashError("libsodium could not start (sodium_init failed)");
}

SigningKey generate_signing_key() {
  init_sodium();
  SigningKey key;
  crypto_sign_ed25519_keypair(key.public_key.data(), key.secret.data());
  return key;
}

KeyId key_id(const PublicKey& key) {
  const auto digest = sha256(key);
  KeyId id{};
  std::copy_n(digest.begin(), id.size(), id.begin());
  return id;
}

std::string public_key_line(const PublicKey& key) {
  return std::string(kPublicTag) + " " + hex(key);
}

PublicKey parse_public_key_line(const std::string& line) {
  const std::string t = trim(line);
  const std::string prefix = std::string(kPublicTag) + " ";
  if (t.rfind(prefix, 0) != 0)
    throw FlashError(std::string("not a glasses public key (a line \"") + kPublicTag + " HEX\")");
  return parse_hex<kPublicKeySize>(t.substr(prefix.size()), "public key");
}

void write_key_files(const SigningKey& key, const std::string& secret_path,
                     const std::string& public_path) {
  if (std::filesystem::exists(public_path))
    throw FlashError(public_path + " exists: keygen never overwrites a key");
  std::string secret_text = std::string(kSecretTag) + " " + hex(key.secret) + "\n";
  write_new_file(secret_path, secret_text, 0600);
  sodium_memzero(secret_text.data(), secret_text.size());
  write_new_file(public_path, public_key_line(key.public_key) + "\n", 0644);
}

SigningKey read_secret_key_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw FlashError("cannot open signing key " + path);
  if ((st.st_mode & 077) != 0)
    throw FlashError("signing key " + path + " may be read by others: chmod 600 " + path);
  std::string text = trim(read_text(path, "signing key"));
  const std::string prefix = std::string(kSecretTag) + " ";
  if (text.rfind(prefix, 0) != 0) {
    sodium_memzero(text.data(), text.size());
    throw FlashError(path + " is not a glasses signing key (made by `glasses flash keygen`)");
  }
  SigningKey key;
  try {
    key.secret = parse_hex<kSecretKeySize>(text.substr(prefix.size()), path);
  } catch (...) {
    sodium_memzero(text.data(), text.size());
    throw;
  }
  sodium_memzero(text.data(), text.size());
  init_sodium();
  crypto_sign_ed25519_sk_to_pk(key.public_key.data(), key.secret.data());
  return key;
}

PublicKey read_public_key_file(const std::string& path) {
  try {
    return parse_public_key_line(read_text(path, "public key"));
  } catch (const FlashError& e) {
    throw FlashError(path + ": " + e.what());
  }
}

void TrustedKeys::add(const PublicKey& key, std::string origin) {
  for (const Entry& e : entries_) {
    if (e.key == key) return;
  }
  entries_.push_back({key, std::move(origin)});
}

void TrustedKeys::revoke(const KeyId& id) {
  revoked_.push_back(id);
}

bool TrustedKeys::revoked(const KeyId& id) const {
  return std::find(revoked_.begin(), revoked_.end(), id) != revoked_.end();
}

const PublicKey* TrustedKeys::find(const KeyId& id) const {
  if (revoked(id)) return nullptr;
  for (const Entry& e : entries_) {
    if (key_id(e.key) == id) return &e.key;
  }
  return nullptr;
}

PublicKey builtin_public_key() {
  return parse_public_key_line(detail::kBuiltinPublicKeyLine);
}

TrustedKeys load_trusted_keys(const std::string& keys_dir, bool with_builtin) {
  TrustedKeys keys;
  if (with_builtin) keys.add(builtin_public_key(), "built in");
  std::error_code ec;
  if (keys_dir.empty() || !std::filesystem::is_directory(keys_dir, ec)) return keys;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(keys_dir, ec)) {
    if (entry.path().extension() == ".pub") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) keys.add(read_public_key_file(f.string()), f.string());
  const auto revoked = std::filesystem::path(keys_dir) / "revoked";
  if (std::filesystem::exists(revoked, ec)) {
    std::istringstream lines(read_text(revoked.string(), "revocation list"));
    std::string line;
    int number = 0;
    while (std::getline(lines, line)) {
      ++number;
      line = trim(line.substr(0, line.find('#')));
      if (line.empty()) continue;
      try {
        keys.revoke(parse_hex<kKeyIdSize>(line, "key id"));
      } catch (const FlashError& e) {
        throw FlashError(revoked.string() + ":" + std::to_string(number) + ": " + e.what());
      }
    }
  }
  return keys;
}

Image sign_image(ImageHeader header, std::vector<std::uint8_t> payload, const SigningKey& key) {
  init_sodium();
  // std::in_range, not a comparison with 0xFFFFFFFF: on 32-bit targets (armhf) size_t cannot
  // exceed it, and gcc's -Wtype-limits rejects the always-false comparison.
  if (!std::in_range<std::uint32_t>(payload.size()))
    throw FlashError("payload larger than 4 GiB");
  header.payload_length = static_cast<std::uint32_t>(payload.size());
  header.sha256 = sha256(payload);
  header.key_id = key_id(key.public_key);
  if (header.created_unix == 0)
    header.created_unix = static_cast<std::uint64_t>(std::time(nullptr));
  Image image;
  const auto hb = encode_header(header);
  image.header = header;
  image.header_bytes.assign(hb.begin(), hb.end());
  image.payload = std::move(payload);
  const std::vector<std::uint8_t> message = image.signed_bytes();
  crypto_sign_ed25519_detached(image.signature.data(), nullptr, message.data(), message.size(),
                               key.secret.data());
  return image;
}

bool verify_signature(std::span<const std::uint8_t> message,
                      std::span<const std::uint8_t, kSignatureSize> signature,
                      const PublicKey& key) {
  init_sodium();
  return crypto_sign_ed25519_verify_detached(signature.data(), message.data(), message.size(),
                                             key.data()) == 0;
}

}  // namespace glasses::flash
