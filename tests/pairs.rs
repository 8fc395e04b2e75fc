//! `pairs` and `tally` (issue 34's blind pairs) on the real binary: the
//! pairs are unnamed and shuffled, the key sits outside their folder, the
//! same seed gives the same bytes, and the tally counts by the key.

use crate::util::{Scratch, fixture, root};

fn list(s: &Scratch) {
    s.write(
        "smiley.png",
        &std::fs::read(fixture("smiley-80x160.png")).unwrap(),
    );
    s.write(
        "wood.png",
        &std::fs::read(root().join("assets/wood.png")).unwrap(),
    );
    s.write("t.textures", b"1 smiley.png\n2 wood.png\n");
}

#[test]
fn pairs_are_blind_shuffled_and_tallied_by_their_key() {
    let s = Scratch::new("pairs");
    list(&s);
    let args = |out: &str, seed: &str| -> Vec<String> {
        [
            "pairs",
            "t.textures",
            "--method",
            "-a nearest",
            "--method",
            "-a atkinson",
            "--method",
            "-a floyd-steinberg",
            "-o",
            out,
            "--seed",
            seed,
        ]
        .map(String::from)
        .to_vec()
    };
    let run = |a: Vec<String>| {
        s.run(&a.iter().map(String::as_str).collect::<Vec<_>>())
            .ok()
            .out
            .status
            .success()
    };
    assert!(run(args("p", "1")) && run(args("q", "1")) && run(args("r", "2")));
    // Two pictures by three methods: 2 x 3 pairs, the form, and the key
    // beside the folder, not in it.
    let mut names: Vec<String> = std::fs::read_dir(s.path("p"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "01.png",
            "02.png",
            "03.png",
            "04.png",
            "05.png",
            "06.png",
            "answers.txt"
        ]
    );
    let key = String::from_utf8(s.read("p.key")).unwrap();
    assert!(
        key.contains("method 1 -a nearest") && key.contains("method 3 -a floyd-steinberg"),
        "{key}"
    );
    // Nothing in the folder names a method.
    for n in &names {
        let bytes = s.read(&format!("p/{n}"));
        let text = String::from_utf8_lossy(&bytes);
        assert!(!text.contains("nearest") && !text.contains("atkinson"), "{n}");
    }
    let pair = image::open(s.path("p/01.png")).unwrap();
    assert_eq!(
        (pair.width(), pair.height()),
        (2 * (4 * 12 + 3 * 160), 2 * (2 * 12 + 160 + 16))
    );
    // The same seed, the same bytes; another seed, another order.
    for n in &names {
        assert_eq!(s.read(&format!("p/{n}")), s.read(&format!("q/{n}")), "{n}");
    }
    assert_eq!(s.read("p.key"), s.read("q.key"));
    assert_ne!(s.read("p.key"), s.read("r.key"));
    // Two viewers: one always left, one always right. Each method is then
    // picked as often as it was on the side picked.
    let pairs: Vec<(String, usize, usize)> = key
        .lines()
        .filter_map(|l| l.strip_prefix("pair "))
        .map(|l| {
            let w: Vec<&str> = l.split(' ').collect();
            (w[0].to_string(), w[2].parse().unwrap(), w[3].parse().unwrap())
        })
        .collect();
    let form = |side: &str| {
        pairs
            .iter()
            .map(|(k, _, _)| format!("{k} {side}\n"))
            .collect::<String>()
    };
    s.write("lefty.txt", form("L").as_bytes());
    s.write("righty.txt", form("R").as_bytes());
    let t = s.run(&["tally", "p.key", "lefty.txt", "righty.txt"]);
    t.ok();
    let table = t.stdout();
    for (a, b) in [(1, 2), (1, 3), (2, 3)] {
        let name = |m: usize| {
            key.lines()
                .find_map(|l| l.strip_prefix(&format!("method {m} ")))
                .unwrap()
                .to_string()
        };
        let row = format!("| {} | {} | 2 | 2 | 0 |", name(a), name(b));
        assert!(table.contains(&row), "{row}\n{table}");
    }
    assert!(
        table.contains("2 viewers; of 6 pairs answered by more than one, 0 alike"),
        "{table}"
    );
    // -o writes the table; the form as it was written counts nothing.
    s.run(&["tally", "p.key", "p/answers.txt", "-o", "tally.md"]).ok();
    assert!(
        String::from_utf8(s.read("tally.md"))
            .unwrap()
            .contains("1 viewer")
    );
}

#[test]
fn pairs_and_tally_refuse_what_would_unblind_or_miscount() {
    let s = Scratch::new("pairs-errors");
    list(&s);
    let m = ["--method", "-a nearest", "--method", "-a atkinson"];
    s.run(
        &[
            &["pairs", "t.textures"][..],
            &m,
            &["-o", "p", "--key-out", "p/key"],
        ]
        .concat(),
    )
    .fails(2, &["--key-out p/key", "outside p"]);
    s.run(&["pairs", "t.textures", "--method", "-a dbs", "-o", "p"])
        .fails(2, &["two --method"]);
    s.run(&[
        "pairs",
        "t.textures",
        "--method",
        "-a dbs",
        "--method",
        "-a nope",
        "-o",
        "p",
    ])
    .fails(2, &["--method '-a nope'", "'nope' is not one of"]);
    s.run(
        &[
            &["pairs", "t.textures"][..],
            &m,
            &["-o", "p", "--key-out", "t.textures"],
        ]
        .concat(),
    )
    .fails(2, &["t.textures"]);
    assert!(!s.path("p").exists());
    s.run(&[&["pairs", "t.textures"][..], &m, &["-o", "p"]].concat())
        .ok();
    s.write("a.txt", b"01 L\n01 R\n");
    s.run(&["tally", "p.key", "a.txt"])
        .fails(1, &["a.txt:2:1", "pair 1 answered twice"]);
    s.write("b.txt", b"09 L\n");
    s.run(&["tally", "p.key", "b.txt"])
        .fails(1, &["b.txt:1:1", "pair 9 is not in the key"]);
    s.write("c.txt", b"01 up\n");
    s.run(&["tally", "p.key", "c.txt"])
        .fails(1, &["c.txt:1:1", "'up' is not a side"]);
    s.run(&["tally", "t.textures", "a.txt"])
        .fails(1, &["t.textures:1:1", "expected a 'method' or a 'pair' line"]);
}
