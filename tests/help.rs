//! The README shows the current `-h` text of every command.

use crate::util::Scratch;

#[test]
fn readme_contains_the_current_help_of_every_command() {
    let readme = std::fs::read_to_string(crate::util::root().join("README.md")).unwrap();
    let s = Scratch::new("help");
    for args in [
        &["-h"][..],
        &["dither", "-h"],
        &["mapmake", "-h"],
        &["preview", "-h"],
        &["report", "-h"],
    ] {
        let r = s.run(args);
        r.ok();
        let help = r.stdout();
        assert!(
            readme.contains(help.trim_end()),
            "README.md lacks the current output of `crazy-tools {}`:\n{help}",
            args.join(" ")
        );
    }
}

#[test]
fn help_and_version_exit_0_and_usage_errors_exit_2() {
    let s = Scratch::new("help-codes");
    s.run(&["--help"]).ok();
    s.run(&["--version"]).ok();
    s.run(&["dither"]).fails(2, &["required"]);
    s.run(&["frobnicate"]).fails(2, &["frobnicate"]);
}
