#include "tls_certificate.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <filesystem>
#include <memory>
#include <stdexcept>

namespace shearflow {
namespace {

struct BioFree {
  void operator()(BIO* bio) const { BIO_free(bio); }
};
struct X509Free {
  void operator()(X509* certificate) const { X509_free(certificate); }
};
struct PkeyFree {
  void operator()(EVP_PKEY* key) const { EVP_PKEY_free(key); }
};

// The oldest queued OpenSSL error as text, and the queue emptied.
std::string openssl_reason() {
  const unsigned long code = ERR_peek_error();
  const char* reason = code ? ERR_reason_error_string(code) : nullptr;
  ERR_clear_error();
  return reason ? reason : "no details from OpenSSL";
}

std::unique_ptr<BIO, BioFree> open_file(const std::string& flag, const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::invalid_argument(flag + " '" + path + "': no such file");
  }
  std::unique_ptr<BIO, BioFree> bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) {
    ERR_clear_error();
    throw std::invalid_argument(flag + " '" + path + "': cannot be read");
  }
  return bio;
}

// Refuses to ask for a passphrase: the server starts unattended.
int no_passphrase(char*, int, int, void*) {
  return 0;
}

}  // namespace

std::string check_tls_files(const TlsFiles& files) {
  const auto certificate_bio = open_file("--tls-cert", files.certificate_file);
  std::unique_ptr<X509, X509Free> certificate(
      PEM_read_bio_X509(certificate_bio.get(), nullptr, no_passphrase, nullptr));
  if (!certificate) {
    throw std::invalid_argument("--tls-cert '" + files.certificate_file +
                                "': not a PEM certificate (" + openssl_reason() + ")");
  }
  const auto key_bio = open_file("--tls-key", files.private_key_file);
  std::unique_ptr<EVP_PKEY, PkeyFree> key(
      PEM_read_bio_PrivateKey(key_bio.get(), nullptr, no_passphrase, nullptr));
  if (!key) {
    throw std::invalid_argument("--tls-key '" + files.private_key_file +
                                "': not an unencrypted PEM private key (" + openssl_reason() + ")");
  }
  if (X509_check_private_key(certificate.get(), key.get()) != 1) {
    ERR_clear_error();
    throw std::invalid_argument("--tls-key '" + files.private_key_file +
                                "' does not belong to the certificate --tls-cert '" +
                                files.certificate_file + "'");
  }
  if (X509_cmp_current_time(X509_get0_notAfter(certificate.get())) < 0) {
    return "the certificate --tls-cert '" + files.certificate_file +
           "' has expired: clients will refuse it";
  }
  if (X509_cmp_current_time(X509_get0_notBefore(certificate.get())) > 0) {
    return "the certificate --tls-cert '" + files.certificate_file +
           "' is not valid yet: clients will refuse it";
  }
  return {};
}

}  // namespace shearflow
