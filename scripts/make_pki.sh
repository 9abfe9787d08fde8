#!/usr/bin/env bash
# Usage: scripts/make_pki.sh OUT [DAYS]
# A demo public-key infrastructure for wbe over DDS Security (docs/security.md), with openssl
# only: an identity CA and a permissions CA (self-signed, EC P-256), and one directory per
# identity under OUT:
#   OUT/serve     wbe serve: publishes every output, reads the inputs and the command topic
#   OUT/sim       wbe sim --dds (a robot bridge): publishes the inputs, reads setpoints, status
#                 and estimates
#   OUT/viewer    reads the estimates and the status; may not command, nor read replies or
#                 setpoints
#   OUT/operator  may command (writes rt/wbe/command, reads every output and the replies)
#   OUT/rig       wbe experiment --dds: the plant and a commander (sim's and operator's grants)
# Each directory holds what `--security DIR` (or dds.security.dir) wants: identity_ca.pem,
# identity.pem, identity_key.pem, permissions_ca.pem, governance.p7s, permissions.p7s. The
# governance (shared) and the permissions (one per identity) are S/MIME-signed by the
# permissions CA. DAYS (default 365) is how long the certificates and grants are valid; the
# topics are the default ones (dds.topic_prefix rt/wbe/, dds.input_prefix rt/icub/) on every
# domain. The CA keys stay in OUT/ca: a demo, not a production setup (docs/security.md says
# how to make real identities).
set -euo pipefail
if [[ $# -lt 1 || $# -gt 2 ]]; then
  echo "usage: $0 OUT [DAYS]" >&2
  exit 2
fi
out="$1"
days="${2:-365}"
if ! command -v openssl >/dev/null; then
  echo "make_pki.sh: openssl not found (apt-get install openssl)" >&2
  exit 2
fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
policy="${here}/security"
mkdir -p "${out}/ca"
ca="${out}/ca"
umask 077

key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }

# The two CAs. Self-signed, CA:true.
# The permissions CA signs the S/MIME documents itself, so it needs digitalSignature: Cyclone
# 0.10.2 verifies the signer for the S/MIME signing purpose.
for which in identity permissions; do
  usage="keyCertSign,cRLSign"
  [[ "${which}" == permissions ]] && usage="digitalSignature,${usage}"
  key "${ca}/${which}_ca_key.pem"
  openssl req -x509 -new -key "${ca}/${which}_ca_key.pem" -days "$((days + 1))" -sha256 \
    -subj "/C=IT/O=wbe demo/CN=wbe demo ${which} CA" \
    -addext "basicConstraints=critical,CA:true" -addext "keyUsage=critical,${usage}" \
    -out "${ca}/${which}_ca.pem"
done

# Validity of the grants: now (minus a minute of clock skew) to the certificates' end.
not_before="$(date -u -d '-1 minute' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+${days} days" +%Y-%m-%dT%H:%M:%S)"

sign() {  # sign IN OUT: S/MIME, signed by the permissions CA, the document in clear text
  openssl smime -sign -text -in "$1" -out "$2" -signer "${ca}/permissions_ca.pem" \
    -inkey "${ca}/permissions_ca_key.pem"
}

sign "${policy}/governance.xml" "${ca}/governance.p7s"

# topics_xml PATTERN...: <topics><topic>P</topic>...</topics>
topics_xml() {
  printf '<topics>'
  for t in "$@"; do printf '<topic>%s</topic>' "$t"; done
  printf '</topics>'
}

estimates=("rt/wbe/*/external_torques" "rt/wbe/joint_torques" "rt/wbe/contacts/*" "rt/wbe/status"
           "rt/wbe/estimate" "rt/wbe/ft_offsets" "rt/diagnostics")
plant_channel=("rt/wbe/*/setpoints" "rt/wbe/setpoints_done")
for id in serve sim viewer operator rig; do
  dir="${out}/${id}"
  mkdir -p "${dir}"
  key "${dir}/identity_key.pem"
  openssl req -new -key "${dir}/identity_key.pem" -subj "/C=IT/O=wbe demo/CN=${id}" \
    -out "${ca}/${id}.csr"
  openssl x509 -req -in "${ca}/${id}.csr" -CA "${ca}/identity_ca.pem" \
    -CAkey "${ca}/identity_ca_key.pem" -CAcreateserial -days "${days}" -sha256 \
    -out "${dir}/identity.pem" 2>/dev/null
  subject="$(openssl x509 -in "${dir}/identity.pem" -noout -subject -nameopt RFC2253)"
  subject="${subject#subject=}"
  case "${id}" in
    serve)
      publish=("rt/wbe/*" "rt/diagnostics")
      subscribe=("rt/icub/*" "rt/wbe/command") ;;
    sim)
      publish=("rt/icub/*")
      subscribe=("${plant_channel[@]}" "${estimates[@]}") ;;
    viewer)
      publish=()
      subscribe=("${estimates[@]}") ;;
    operator)
      publish=("rt/wbe/command")
      subscribe=("rt/wbe/command_reply" "${plant_channel[@]}" "${estimates[@]}") ;;
    rig)
      publish=("rt/icub/*" "rt/wbe/command")
      subscribe=("rt/wbe/command_reply" "${plant_channel[@]}" "${estimates[@]}") ;;
  esac
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo "<!-- wbe demo permissions of '${id}' (scripts/make_pki.sh; docs/security.md) -->"
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
    echo '     xsi:noNamespaceSchemaLocation="omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    echo "    <grant name=\"wbe_${id}\">"
    echo "      <subject_name>${subject}</subject_name>"
    echo "      <validity><not_before>${not_before}</not_before>"
    echo "                <not_after>${not_after}</not_after></validity>"
    echo '      <allow_rule>'
    echo '        <domains><id_range><min>0</min><max>230</max></id_range></domains>'
    if [[ ${#publish[@]} -gt 0 ]]; then
      echo "        <publish>$(topics_xml "${publish[@]}")</publish>"
    fi
    echo "        <subscribe>$(topics_xml "${subscribe[@]}")</subscribe>"
    echo '      </allow_rule>'
    echo '      <default>DENY</default>'
    echo '    </grant>'
    echo '  </permissions>'
    echo '</dds>'
  } >"${ca}/${id}_permissions.xml"
  sign "${ca}/${id}_permissions.xml" "${dir}/permissions.p7s"
  cp "${ca}/identity_ca.pem" "${ca}/permissions_ca.pem" "${ca}/governance.p7s" "${dir}/"
  chmod 0644 "${dir}"/*.pem "${dir}"/*.p7s
  chmod 0600 "${dir}/identity_key.pem"
  chmod 0755 "${dir}"
done
chmod 0755 "${out}"
echo "make_pki.sh: identities serve, sim, viewer, operator, rig in ${out} (valid ${days} days)"
