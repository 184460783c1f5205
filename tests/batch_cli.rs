//! `chimes batch` end to end through the binary: command lines are checked at plan time, tasks run as
//! child processes of the same executable, and bad selections fail with a one-line message.
mod cli_common;
use cli_common::{chimes_in as chimes, text};

#[test]
fn plan_checks_command_lines_and_run_executes_children() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(d.path().join("m")).unwrap();
    std::fs::write(
        d.path().join("m/bad.toml"),
        "[[scenario]]\ncommand = 'info'\nargs = ['--bogus']\n",
    )
    .unwrap();
    let o = chimes(d.path(), &["batch", "plan", "m/bad.toml"]);
    assert!(!o.status.success());
    let t = text(&o);
    assert!(
        t.contains("bad.toml") && t.contains("--bogus") && t.lines().count() == 1,
        "{t}"
    );
    assert!(!t.contains("panicked"), "{t}");

    std::fs::write(
        d.path().join("m/good.toml"),
        "out_dir = 'out'\n[[scenario]]\ncommand = 'info'\n",
    )
    .unwrap();
    // the task file lives elsewhere than the manifest: workdir is stored relative to it
    let o = chimes(
        d.path(),
        &["batch", "plan", "m/good.toml", "--out", "plans/t.jsonl"],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("1 tasks"));
    let o = chimes(
        d.path(),
        &["batch", "run", "plans/t.jsonl", "--shard", "0/1"],
    );
    assert!(o.status.success(), "{}", text(&o));
    let out = d.path().join("m/out");
    let dirs: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(dirs.len(), 1);
    let log = std::fs::read_to_string(dirs[0].join("batch.log")).unwrap();
    assert!(log.starts_with("chimes "), "{log}");
    let o = chimes(d.path(), &["batch", "run", "plans/t.jsonl", "--task", "0"]);
    assert!(text(&o).contains("skipped"), "{}", text(&o));
    let o = chimes(d.path(), &["batch", "status", "plans/t.jsonl"]);
    assert!(text(&o).contains("1 of 1 tasks done"), "{}", text(&o));

    for bad in [&["--shard", "2/2"][..], &["--task", "5"][..]] {
        let mut a = vec!["batch", "run", "plans/t.jsonl"];
        a.extend_from_slice(bad);
        let o = chimes(d.path(), &a);
        assert!(!o.status.success());
        assert!(!text(&o).contains("panicked"), "{}", text(&o));
    }
}
