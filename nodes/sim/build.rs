//! The parameters' descriptions from the config's doc comments (multibot-paramdoc).

fn main() {
    multibot_paramdoc::write("src/config.rs", "Config", &[], "param_docs.rs");
}
