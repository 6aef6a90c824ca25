//! The parameters' descriptions from the config's doc comments (multibot-paramdoc).

fn main() {
    multibot_paramdoc::write("src/main.rs", "Config", &[], "param_docs.rs");
    multibot_paramdoc::write(
        "src/bin/multibot_discovery_probe.rs",
        "Config",
        &[],
        "param_docs_discovery_probe.rs",
    );
}
