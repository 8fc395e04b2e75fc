//! docs/help.md shows the current `-h` text of every command.

use crate::util::Scratch;

#[test]
fn docs_help_is_the_current_help_of_every_command() {
    let path = crate::util::root().join("docs/help.md");
    let s = Scratch::new("help");
    let mut page = String::from(
        "# Every command's `--help`\n\nThe short help (`-h`) of each command, as the binary prints it (`tests/help.rs`\n\
         keeps this page equal to it). `crazy-tools COMMAND --help` says more.\n",
    );
    for args in [
        &["-h"][..],
        &["dither", "-h"],
        &["mapmake", "-h"],
        &["preview", "-h"],
        &["walk", "-h"],
        &["sheet", "-h"],
        &["report", "-h"],
        &["disk", "-h"],
        &["site", "-h"],
        &["serve", "-h"],
        &["edit", "-h"],
        &["pairs", "-h"],
        &["tally", "-h"],
    ] {
        let r = s.run(args);
        r.ok();
        let help = r.stdout();
        page += &format!(
            "\n## `crazy-tools {}`\n\n```text\n{}\n```\n",
            args.join(" "),
            help.trim_end()
        );
    }
    // UPDATE_GOLDEN=1 rewrites the page from the binary.
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, &page).unwrap();
    }
    let docs = std::fs::read_to_string(&path).unwrap();
    assert!(
        docs == page,
        "docs/help.md is not the binary's current help (UPDATE_GOLDEN=1 cargo test help:: rewrites it)"
    );
}

#[test]
fn help_and_version_exit_0_and_usage_errors_exit_2() {
    let s = Scratch::new("help-codes");
    s.run(&["--help"]).ok();
    s.run(&["--version"]).ok();
    s.run(&["dither"]).fails(2, &["required"]);
    s.run(&["frobnicate"]).fails(2, &["frobnicate"]);
}

/// Every structured option checks its value while the command line is
/// parsed: a bad value is a usage error (exit 2) naming the option and the
/// value, never an input file, and nothing is read or written.
#[test]
fn bad_option_values_are_usage_errors_that_name_the_option() {
    let s = Scratch::new("option-values");
    let map = crate::util::root().join("maps/arena1.txt").display().to_string();
    let sym = crate::util::root().join("maps/arena1.sym").display().to_string();
    let preview = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["preview", "--map", &map, "--symbols", &sym, "-o", "f.png"]
            .iter()
            .map(|a| a.to_string())
            .collect();
        v.extend(extra.iter().map(|a| a.to_string()));
        v
    };
    let dither = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["dither", "in.png", "-o", "out.bitmap"]
            .iter()
            .map(|a| a.to_string())
            .collect();
        v.extend(extra.iter().map(|a| a.to_string()));
        v
    };
    let cases: Vec<(Vec<String>, &[&str])> = vec![
        (preview(&["--theta", "70"]), &["--theta 70: out of range 0..63"]),
        (preview(&["--theta", "-1"]), &["--theta -1: out of range 0..63"]),
        (
            preview(&["--theta", "east"]),
            &["--theta east: not a whole number"],
        ),
        (preview(&["--pos", "2"]), &["--pos 2: not X,Y"]),
        (preview(&["--pos", "2,x"]), &["--pos 2,x: 'x' is not a number"]),
        (
            preview(&["--raw-pos", "512,70000"]),
            &["--raw-pos 512,70000: '70000' is not an integer 0..65535"],
        ),
        (preview(&["--raw-pos", "-1,3"]), &["--raw-pos -1,3"]),
        (
            preview(&["--raw-dir", "16385,1", "--raw-cam", "0,-128"]),
            &["--raw-dir 16385,1: out of range -16384..16384"],
        ),
        (
            preview(&["--raw-dir", "0,0", "--raw-cam", "0,-128"]),
            &["--raw-dir 0,0: not a direction"],
        ),
        (
            preview(&["--raw-dir", "16384,0", "--raw-cam", "0,-300"]),
            &["--raw-cam 0,-300: out of range -204..204"],
        ),
        (preview(&["--raw-dir", "16384,0"]), &["--raw-cam", "required"]),
        (
            preview(&["--raw-dir", "16384,0", "--raw-cam", "0,-128", "--theta", "3"]),
            &["--raw-dir", "cannot be used with", "--theta"],
        ),
        (
            preview(&["--texture", "300=a.png"]),
            &["--texture 300=a.png: the number must be 1..236"],
        ),
        (preview(&["--texture", "a.png"]), &["--texture a.png: not N=PATH"]),
        (
            preview(&["--fov", "200"]),
            &["--fov 200: out of range 10..150 degrees"],
        ),
        (
            preview(&["--size", "2x64"]),
            &["--size", "map sides are 3..128 squares, not 2"],
        ),
        (
            preview(&["--colors", "black,red"]),
            &["--colors black,red: needs exactly four colours, got 2"],
        ),
        (
            dither(&["--colors", "black,mauve,blue,red"]),
            &["--colors", "unknown colour 'mauve'"],
        ),
        (
            dither(&["--rgb", "000000,c0311d,000096,zzzzzz"]),
            &["--rgb", "'zzzzzz' is not a colour"],
        ),
        (
            dither(&["--strength", "1.5"]),
            &["--strength 1.5: out of range 0..1"],
        ),
        (
            dither(&["--strength", "lots"]),
            &["--strength lots: not a number"],
        ),
    ];
    for (args, needles) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let r = s.run(&args);
        r.fails(2, needles);
        assert!(
            !r.stderr().contains("arena1"),
            "names an input file: {}",
            r.stderr()
        );
    }
    assert!(crate::util::walk(&s.dir).is_empty(), "{}", s.listing());
}

/// Help fits the terminal: at 80 columns (`COLUMNS`, as when the terminal's
/// size is unknown) no line of any command's `-h` or `--help` is wider, an
/// example is never broken by the wrapping, `-h` is the short one (no
/// examples) and `-j` shows only on commands that work in parallel.
#[test]
fn help_fits_80_columns_and_short_help_is_short() {
    let help = |args: &[&str], cols: &str| -> String {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_crazy-tools"))
            .args(args)
            .env("COLUMNS", cols)
            .output()
            .unwrap();
        assert!(out.status.success(), "{args:?}");
        String::from_utf8(out.stdout).unwrap()
    };
    let commands = [
        "", "dither", "mapmake", "preview", "walk", "sheet", "report", "disk", "site", "serve", "edit",
        "pairs", "tally",
    ];
    for c in commands {
        let args = |h: &'static str| -> Vec<&str> { [c, h].into_iter().filter(|a| !a.is_empty()).collect() };
        let (short, long) = (help(&args("-h"), "80"), help(&args("--help"), "80"));
        for (text, h) in [(&short, "-h"), (&long, "--help")] {
            for l in text.lines() {
                assert!(
                    l.chars().count() <= 80,
                    "crazy-tools {c} {h}: {} columns: {l}",
                    l.chars().count()
                );
            }
        }
        let examples = |t: &str| t.split_once("Examples:").map(|(_, e)| e.to_string());
        if !c.is_empty() && c != "tally" {
            assert!(
                examples(&short).is_none(),
                "crazy-tools {c} -h shows the examples"
            );
            let wide = help(&args("--help"), "100");
            assert_eq!(
                examples(&long),
                examples(&wide),
                "crazy-tools {c} --help: an example wraps at 80"
            );
            assert!(short.lines().count() < long.lines().count(), "{c}");
        }
        let jobs = short.contains("-j, --jobs");
        assert_eq!(
            jobs,
            !matches!(c, "" | "serve" | "tally"),
            "crazy-tools {c} -h: -j shown = {jobs}"
        );
    }
    // The colours --colors takes are listed, and --view is said in words.
    let dither = help(&["dither", "--help"], "100")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        dither.contains("light-blue, light-grey")
            && dither.contains("TV at about 2 m")
            && dither.contains("monitor at 60 cm"),
        "{dither}"
    );
}
