//! How the CLI reaches a graspd that serves TLS or requires a bearer token: the CA to trust for
//! `https://` URLs and the token to present, the same for every command and both transports.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result, anyhow};
use grasp_api::pb::grasp_planner_client::GraspPlannerClient;
use tonic::transport::{Certificate, Channel, ClientTlsConfig, Endpoint};

#[derive(Debug, Clone, Default, clap::Args)]
pub struct Access {
    /// PEM certificate of the CA that signed graspd's certificate, for `https://` URLs (graspd
    /// started with --tls-cert).
    #[arg(long, env = "GRASPD_CA_CERT")]
    pub ca_cert: Option<PathBuf>,
    /// The bearer token graspd requires (started with --auth-token-file); prefer the
    /// environment variable, which other users of the machine cannot see.
    #[arg(long, env = "GRASPD_TOKEN", hide_env_values = true)]
    pub token: Option<String>,
}

impl Access {
    fn ca_pem(&self) -> Result<Option<Vec<u8>>> {
        self.ca_cert
            .as_ref()
            .map(|path| {
                std::fs::read(path).with_context(|| format!("reading the CA {}", path.display()))
            })
            .transpose()
    }

    /// A REST client that trusts the CA, if one is given.
    pub fn rest_client(&self, timeout: Option<Duration>) -> Result<reqwest::Client> {
        let mut builder = reqwest::Client::builder();
        if let Some(pem) = self.ca_pem()? {
            let ca = reqwest::Certificate::from_pem(&pem).context("the CA certificate")?;
            builder = builder.add_root_certificate(ca);
        }
        if let Some(timeout) = timeout {
            builder = builder.timeout(timeout);
        }
        builder.build().context("building the HTTP client")
    }

    /// A REST request with the token, if one is given.
    pub fn authorize_rest(&self, request: reqwest::RequestBuilder) -> reqwest::RequestBuilder {
        match &self.token {
            Some(token) => request.bearer_auth(token),
            None => request,
        }
    }

    /// The gRPC endpoint of `url`, in TLS trusting the CA when the URL is `https://`.
    pub fn grpc_endpoint(&self, url: &str) -> Result<Endpoint> {
        let endpoint =
            Endpoint::from_shared(url.to_owned()).with_context(|| format!("{url} is not a URL"))?;
        if !url.starts_with("https://") {
            return Ok(endpoint);
        }
        let mut tls = ClientTlsConfig::new();
        if let Some(pem) = self.ca_pem()? {
            tls = tls.ca_certificate(Certificate::from_pem(pem));
        }
        endpoint
            .tls_config(tls)
            .map_err(|e| anyhow!("TLS settings for {url}: {e}"))
    }

    /// A gRPC client connected to `url`, with no message size limit of its own (the server
    /// sets the limits).
    pub async fn grpc_client(&self, url: &str) -> Result<GraspPlannerClient<Channel>> {
        let channel = self
            .grpc_endpoint(url)?
            .connect()
            .await
            .map_err(|e| anyhow!("cannot reach graspd at {url}: {e}"))?;
        Ok(GraspPlannerClient::new(channel)
            .max_decoding_message_size(usize::MAX)
            .max_encoding_message_size(usize::MAX))
    }

    /// A gRPC refusal as the CLI reports it.
    pub fn refused(status: &tonic::Status) -> anyhow::Error {
        anyhow!(
            "graspd refused the request ({:?}): {}",
            status.code(),
            status.message()
        )
    }

    /// A gRPC call's message with the token, if one is given.
    pub fn authorize_grpc<T>(&self, message: T) -> Result<tonic::Request<T>> {
        let mut request = tonic::Request::new(message);
        if let Some(token) = &self.token {
            let value = format!("Bearer {token}")
                .parse()
                .map_err(|_| anyhow!("the token holds characters a header cannot carry"))?;
            request.metadata_mut().insert("authorization", value);
        }
        Ok(request)
    }
}
