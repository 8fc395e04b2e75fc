//! What every process pays before its work (issue 36): the binary loads
//! no C++ runtime of its own (the FLIP judge's libstdc++ is linked in
//! statically, `.cargo/config.toml`). Speed itself is the process bench's
//! (`cargo bench --bench process`).

use std::process::Command;

/// The dynamic loader's list of what the binary loads (what `ldd` prints:
/// with `LD_TRACE_LOADED_OBJECTS` set, glibc's loader lists the objects
/// and runs nothing) has no libstdc++.
#[test]
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn the_binary_loads_no_libstdcxx() {
    let out = Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
        .env("LD_TRACE_LOADED_OBJECTS", "1")
        .output()
        .expect("run crazy-tools");
    let listed = String::from_utf8_lossy(&out.stdout);
    assert!(listed.contains("libc.so"), "not the loader's list: {listed}");
    assert!(
        !listed.contains("libstdc++"),
        "the binary loads libstdc++:\n{listed}"
    );
}
