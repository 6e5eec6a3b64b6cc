//! Integration tests of the server: the page's files over `app()` directly, and sessions
//! over real WebSockets on loopback.

mod assets;
mod http;
mod sessions;
