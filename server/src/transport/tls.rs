//! TLS on both ports from one certificate and key (PEM files), with rustls and its ring
//! provider; optionally, gRPC callers must present a client certificate signed by a given CA.
//!
//! The files are read once at startup: a rotated certificate takes a restart (a rolling restart
//! drains in-flight work, see `serve`).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use rustls::pki_types::pem::PemObject;
use rustls::pki_types::{CertificateDer, PrivateKeyDer};
use tokio_rustls::TlsAcceptor;

/// Where the server's certificate chain, its key and the optional client CA are.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TlsFiles {
    /// PEM certificate chain, the server's own certificate first.
    pub cert: PathBuf,
    /// PEM private key (PKCS#8, PKCS#1 or SEC1).
    pub key: PathBuf,
    /// PEM certificates of the CA that signs gRPC client certificates; when set, a gRPC caller
    /// without one signed by it fails the handshake.
    pub client_ca: Option<PathBuf>,
}

/// The REST port's acceptor. It offers HTTP/1.1 only by ALPN: the REST server speaks nothing
/// else.
pub fn http_acceptor(files: &TlsFiles) -> anyhow::Result<TlsAcceptor> {
    let certs = CertificateDer::pem_file_iter(&files.cert)
        .and_then(|certs| certs.collect::<Result<Vec<_>, _>>())
        .with_context(|| format!("reading the TLS certificate {}", files.cert.display()))?;
    anyhow::ensure!(
        !certs.is_empty(),
        "{} holds no certificate",
        files.cert.display()
    );
    let key = PrivateKeyDer::from_pem_file(&files.key)
        .with_context(|| format!("reading the TLS key {}", files.key.display()))?;
    // ring rather than rustls's preferred aws-lc-rs, whose build needs CMake and a C toolchain
    // and minutes more per cold build; rustls marks ring's provider deprecated because it has no
    // post-quantum key exchange, which the cell's TLS does not rely on. tonic's gRPC side uses
    // the same provider (its `tls-ring` feature).
    #[allow(deprecated)]
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let mut config = rustls::ServerConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .context("the TLS protocol versions")?
        .with_no_client_auth()
        .with_single_cert(certs, key)
        .context("the TLS certificate and key do not form an identity")?;
    config.alpn_protocols = vec![b"http/1.1".to_vec()];
    Ok(TlsAcceptor::from(Arc::new(config)))
}

/// The gRPC port's TLS settings (tonic builds its rustls configuration from the same files).
pub fn grpc_config(files: &TlsFiles) -> anyhow::Result<tonic::transport::ServerTlsConfig> {
    let identity = tonic::transport::Identity::from_pem(read(&files.cert)?, read(&files.key)?);
    let mut config = tonic::transport::ServerTlsConfig::new().identity(identity);
    if let Some(ca) = &files.client_ca {
        config = config.client_ca_root(tonic::transport::Certificate::from_pem(read(ca)?));
    }
    Ok(config)
}

fn read(path: &Path) -> anyhow::Result<Vec<u8>> {
    std::fs::read(path).with_context(|| format!("reading {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_identity(dir: &Path) -> TlsFiles {
        let cert = rcgen::generate_simple_self_signed(vec!["localhost".into()]).unwrap();
        let files = TlsFiles {
            cert: dir.join("cert.pem"),
            key: dir.join("key.pem"),
            client_ca: None,
        };
        std::fs::write(&files.cert, cert.cert.pem()).unwrap();
        std::fs::write(&files.key, cert.key_pair.serialize_pem()).unwrap();
        files
    }

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("graspd-tls-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_certificate_and_its_key_make_both_configurations() {
        let files = write_identity(&temp_dir("ok"));
        http_acceptor(&files).unwrap();
        grpc_config(&files).unwrap();
    }

    #[test]
    fn a_key_that_does_not_match_the_certificate_is_refused_at_startup() {
        let dir = temp_dir("mismatch");
        let files = write_identity(&dir);
        let other = rcgen::generate_simple_self_signed(vec!["localhost".into()]).unwrap();
        std::fs::write(&files.key, other.key_pair.serialize_pem()).unwrap();
        let Err(e) = http_acceptor(&files) else {
            panic!("accepted")
        };
        assert!(format!("{e:#}").contains("identity"), "{e:#}");
    }

    #[test]
    fn a_missing_or_empty_certificate_file_names_the_file() {
        let dir = temp_dir("missing");
        let mut files = write_identity(&dir);
        files.cert = dir.join("absent.pem");
        let Err(e) = http_acceptor(&files) else {
            panic!("accepted")
        };
        assert!(format!("{e:#}").contains("absent.pem"), "{e:#}");
        std::fs::write(dir.join("empty.pem"), "").unwrap();
        files.cert = dir.join("empty.pem");
        let Err(e) = http_acceptor(&files) else {
            panic!("accepted")
        };
        assert!(format!("{e:#}").contains("no certificate"), "{e:#}");
    }
}
