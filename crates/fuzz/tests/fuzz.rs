//! The fuzz targets, one module per input that comes from outside.

mod arena;
mod mcap;
mod tables;
mod websocket;
