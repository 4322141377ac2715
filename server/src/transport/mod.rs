//! What stands between a socket and a handler: the connection limit, TLS, the HTTP/1.1 accept
//! loop with its client timeouts, and the bearer token both transports require when one is set.

pub mod auth;
pub mod connections;
pub mod http;
pub mod tls;
