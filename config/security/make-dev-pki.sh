#!/bin/sh
# Development PKI for afsd-feeder DDS Security: one CA (identity and permissions), the three
# identities of permissions.xml, signed governance and permissions, and one Fast DDS profile per
# identity from the shipped network profile ../fastdds-profile-secure.xml.in. For a rig, keep the
# CA key offline and issue identities per host and operator.
#
# Usage: make-dev-pki.sh OUT_DIR      (OUT_DIR is created; nothing is written beside this script)
set -eu
out=${1:?usage: make-dev-pki.sh OUT_DIR}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)
cd "$out"

# The CA signs identity certificates and the governance/permissions documents. ECDSA P-256 is
# what Fast DDS's PKI-DH supports besides RSA 2048.
openssl ecparam -name prime256v1 -genkey -noout -out ca-key.pem
openssl req -new -x509 -sha256 -days 3650 -key ca-key.pem -out ca-cert.pem -subj "/C=DE/O=AFSD rig/CN=afsd CA"

for identity in afsd-feederd afsd-operator afsd-monitor; do
  openssl ecparam -name prime256v1 -genkey -noout -out "$identity-key.pem"
  openssl req -new -sha256 -key "$identity-key.pem" -out "$identity.csr" -subj "/C=DE/O=AFSD rig/CN=$identity"
  openssl x509 -req -sha256 -days 3650 -in "$identity.csr" -CA ca-cert.pem -CAkey ca-key.pem \
    -CAcreateserial -out "$identity-cert.pem" 2>/dev/null
  rm "$identity.csr"
  sed -e "s|@SECURITY_DIR@|$out|g" -e "s|@IDENTITY@|$identity|g" \
    "$here/../fastdds-profile-secure.xml.in" > "profile-$identity.xml"
done

# S/MIME signatures in text form, as the Access-Permissions plugin reads them.
openssl smime -sign -text -in "$here/governance.xml" -out governance.p7s -signer ca-cert.pem -inkey ca-key.pem
openssl smime -sign -text -in "$here/permissions.xml" -out permissions.p7s -signer ca-cert.pem -inkey ca-key.pem
chmod 600 ./*-key.pem
echo "PKI written to $out"
