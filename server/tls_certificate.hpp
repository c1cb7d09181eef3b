#pragma once

#include <string>

namespace shearflow {

// The PEM files an HTTPS server presents: its certificate (chain) and private key.
struct TlsFiles {
  std::string certificate_file;  // --tls-cert
  std::string private_key_file;  // --tls-key
};

// Checks that both files can be read, hold a PEM certificate and an unencrypted PEM
// private key, and that the key belongs to the certificate. Throws std::invalid_argument
// naming the flag and the file otherwise. Returns a warning ("" when none), e.g. for a
// certificate that has expired or is not yet valid.
std::string check_tls_files(const TlsFiles& files);

}  // namespace shearflow
