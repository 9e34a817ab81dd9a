"""A throw-away certificate authority for trying mutual TLS on one machine (tests, docs).

Not for a fleet: the CA key sits unencrypted next to the certificates. A real deployment keeps
its CA offline and signs each robot's certificate signing request (see docs/transport.md).
Every peer certificate names the peer in its common name (which zenoh's access control
matches with ``cert_common_names``) and carries ``localhost`` and ``127.0.0.1`` as subject
alternative names, so one certificate serves for both listening and connecting on loopback.

    python -m cogarch.transport.certificates DIR robot_a robot_b watcher

writes ``DIR/ca.pem`` and, for each name, ``DIR/<name>.pem`` (certificate) and
``DIR/<name>-key.pem`` (private key). Needs the ``cryptography`` package (the ``dist`` extra).
"""

from __future__ import annotations

import argparse
import datetime
import ipaddress
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from cogarch.transport.bus import TransportError


@dataclass(frozen=True)
class PeerFiles:
    """Where one peer's certificate and key were written."""

    name: str
    certificate: Path
    private_key: Path


def _crypto():  # type: ignore[no-untyped-def]
    try:
        from cryptography import x509
        from cryptography.hazmat.primitives import hashes, serialization
        from cryptography.hazmat.primitives.asymmetric import ec
        from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID
    except ImportError as exc:
        raise TransportError("making test certificates needs the cryptography package: "
                             "pip install 'cogarch[dist]'  (or: pip install cryptography)") \
            from exc
    return x509, hashes, serialization, ec, ExtendedKeyUsageOID, NameOID


def make_test_ca(directory: str | Path, peers: Sequence[str], *,
                 days: int = 30) -> tuple[Path, dict[str, PeerFiles]]:
    """Write a new CA and one certificate per peer name into ``directory``.

    Returns:
        the CA certificate's path and, per peer name, its :class:`PeerFiles`.
    """
    x509, hashes, serialization, ec, eku, name_oid = _crypto()
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    now = datetime.datetime.now(datetime.timezone.utc)
    start, end = now - datetime.timedelta(minutes=5), now + datetime.timedelta(days=days)
    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_name = x509.Name([x509.NameAttribute(name_oid.COMMON_NAME, "cogarch test CA")])
    ca_cert = (x509.CertificateBuilder().subject_name(ca_name).issuer_name(ca_name)
               .public_key(ca_key.public_key()).serial_number(x509.random_serial_number())
               .not_valid_before(start).not_valid_after(end)
               .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
               .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=True,
                                            crl_sign=True, content_commitment=False,
                                            key_encipherment=False, data_encipherment=False,
                                            key_agreement=False, encipher_only=False,
                                            decipher_only=False), critical=True)
               .sign(ca_key, hashes.SHA256()))
    ca_path = out / "ca.pem"
    ca_path.write_bytes(ca_cert.public_bytes(serialization.Encoding.PEM))
    files: dict[str, PeerFiles] = {}
    for name in peers:
        key = ec.generate_private_key(ec.SECP256R1())
        cert = (x509.CertificateBuilder()
                .subject_name(x509.Name([x509.NameAttribute(name_oid.COMMON_NAME, name)]))
                .issuer_name(ca_name).public_key(key.public_key())
                .serial_number(x509.random_serial_number())
                .not_valid_before(start).not_valid_after(end)
                .add_extension(x509.SubjectAlternativeName([
                    x509.DNSName("localhost"),
                    x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]), critical=False)
                .add_extension(x509.ExtendedKeyUsage([eku.SERVER_AUTH, eku.CLIENT_AUTH]),
                               critical=False)
                .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
                .sign(ca_key, hashes.SHA256()))
        cert_path, key_path = out / f"{name}.pem", out / f"{name}-key.pem"
        cert_path.write_bytes(cert.public_bytes(serialization.Encoding.PEM))
        key_path.write_bytes(key.private_bytes(serialization.Encoding.PEM,
                                               serialization.PrivateFormat.PKCS8,
                                               serialization.NoEncryption()))
        key_path.chmod(0o600)
        files[name] = PeerFiles(name, cert_path, key_path)
    return ca_path, files


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("directory")
    parser.add_argument("peers", nargs="+", help="one certificate per name (its common name)")
    parser.add_argument("--days", type=int, default=30)
    args = parser.parse_args(argv)
    ca, files = make_test_ca(args.directory, args.peers, days=args.days)
    print(f"CA: {ca}")
    for peer in files.values():
        print(f"{peer.name}: {peer.certificate}  {peer.private_key}")


if __name__ == "__main__":
    main()
