#!/usr/bin/env python3
"""A missing, expired or mismatched security file is a startup error naming it (docs/security.md).

Each case copies the demo `viewer` identity of scripts/make_pki.sh, breaks one file and runs
`wbe echo status --security DIR` (and `wbe serve` for the first): exit status 2, a `wbe: error:`
line naming the file and the reason, and no participant (so nothing is retried or hangs).
Usage: bad_files_test.py WBE SOURCE_DIR DOMAIN
"""
import os
import shutil
import subprocess
import sys
import tempfile


def run_wbe(wbe, args):
    return subprocess.run([wbe] + args, capture_output=True, text=True, timeout=60)


def main():
    wbe, source, domain = sys.argv[1:4]
    failures = []
    with tempfile.TemporaryDirectory(prefix="wbe_secbad_") as tmp:
        pki = os.path.join(tmp, "pki")
        subprocess.run([os.path.join(source, "scripts", "make_pki.sh"), pki], check=True,
                       capture_output=True)
        ca = os.path.join(pki, "ca")

        def variant(name, change):
            d = os.path.join(tmp, name)
            shutil.copytree(os.path.join(pki, "viewer"), d)
            change(d)
            return d

        def openssl(*args):
            subprocess.run(["openssl", *args], check=True, capture_output=True)

        def expired_identity(d):
            openssl("x509", "-req", "-in", os.path.join(ca, "viewer.csr"), "-CA",
                    os.path.join(ca, "identity_ca.pem"), "-CAkey",
                    os.path.join(ca, "identity_ca_key.pem"), "-days", "-1", "-out",
                    os.path.join(d, "identity.pem"))

        def foreign_identity(d):  # a certificate from another CA, with its own key
            openssl("req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256",
                    "-nodes", "-keyout", os.path.join(d, "identity_key.pem"), "-out",
                    os.path.join(d, "identity.pem"), "-days", "30", "-subj",
                    "/C=IT/O=wbe demo/CN=viewer")

        def governance_by_identity_ca(d):  # signed, but not by permissions_ca.pem
            openssl("smime", "-sign", "-text", "-in",
                    os.path.join(source, "scripts/security/governance.xml"), "-out",
                    os.path.join(d, "governance.p7s"), "-signer",
                    os.path.join(ca, "identity_ca.pem"), "-inkey",
                    os.path.join(ca, "identity_ca_key.pem"))

        def tampered_permissions(d):
            path = os.path.join(d, "permissions.p7s")
            text = open(path).read().replace("rt/wbe/status", "rt/wbe/comman")
            open(path, "w").write(text)

        cases = [
            ("missing", lambda d: os.remove(os.path.join(d, "governance.p7s")),
             "governance.p7s", "missing"),
            ("expired", expired_identity, "identity.pem", "expired"),
            ("wrong_key", lambda d: shutil.copy(os.path.join(pki, "operator", "identity_key.pem"),
                                                d),
             "identity_key.pem", "is not the private key of"),
            ("foreign_ca", foreign_identity, "identity.pem", "is not issued by"),
            ("other_permissions",
             lambda d: shutil.copy(os.path.join(pki, "operator", "permissions.p7s"), d),
             "permissions.p7s", "no grant for subject 'CN=viewer,O=wbe demo,C=IT'"),
            ("governance_signer", governance_by_identity_ca, "governance.p7s",
             "not signed by"),
            ("tampered", tampered_permissions, "permissions.p7s", "not signed by"),
            ("not_a_certificate",
             lambda d: open(os.path.join(d, "permissions_ca.pem"), "w").write("hello\n"),
             "permissions_ca.pem", "not a PEM certificate"),
        ]
        for name, change, file, reason in cases:
            d = variant(name, change)
            commands = [["echo", "status", "--domain", domain, "--timeout", "1"]]
            if name == "missing":
                commands.append(["serve", "--domain", domain])
            for command in commands:
                r = run_wbe(wbe, command + ["--security", d])
                line = r.stderr.strip()
                want = os.path.join(d, file)
                ok = (r.returncode == 2 and line.startswith("wbe: error: DDS security: " + want)
                      and reason in line)
                print(f"{name} ({command[0]}): exit {r.returncode}: {line}")
                if not ok:
                    failures.append(f"{name} ({command[0]}): expected exit 2 naming {want} and "
                                    f"'{reason}', got exit {r.returncode}: {line}")
        # Not a directory at all.
        r = run_wbe(wbe, ["echo", "status", "--domain", domain, "--timeout", "1", "--security",
                          os.path.join(tmp, "nowhere")])
        print(f"no directory: exit {r.returncode}: {r.stderr.strip()}")
        if r.returncode != 2 or "nowhere: not a directory" not in r.stderr:
            failures.append(f"no directory: exit {r.returncode}: {r.stderr.strip()}")
    if failures:
        sys.exit("FAIL:\n  " + "\n  ".join(failures))
    print("PASS")


if __name__ == "__main__":
    main()
