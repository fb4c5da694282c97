"""The output planner: every check before any work, then all files or none."""

from __future__ import annotations

import pytest

from vibtool.errors import InputError
from vibtool.outputs.plan import (
    COLUMNS,
    FIGURE,
    REPORT,
    STDOUT,
    TUNING,
    OutputKind,
    Plan,
    output_for,
    plan_files,
)

STRICT = OutputKind("timeline", {".csv": "csv", ".parquet": "parquet"}, binary=("parquet",))


def flag(name: str) -> str:
    return {"overwrite": "--force"}.get(name, "--" + name.replace("_", "-"))


def test_format_from_suffix_explicit_or_default(tmp_path):
    assert output_for("timeline", tmp_path / "a.PQ", COLUMNS).format == "parquet"
    # a suffix vibtool does not know is refused, not written as CSV under that name
    with pytest.raises(InputError, match="not a columns format"):
        output_for("timeline", tmp_path / "a.txt", COLUMNS)
    assert output_for("timeline", tmp_path / "a.csv", COLUMNS, format="json").format == "json"
    assert output_for("plot", tmp_path / "a.svg", FIGURE).format == "svg"
    out = output_for("timeline", STDOUT, COLUMNS, stdout_format="table", terminal=True)
    assert out.path is None and out.format == "table"
    assert output_for("tuning", STDOUT, TUNING).format == "toml"
    with pytest.raises(InputError, match="not a figure format; use .png, .pdf, .svg"):
        output_for("plot", tmp_path / "a.txt", FIGURE)
    with pytest.raises(InputError, match="not a timeline format"):
        output_for("timeline", tmp_path / "a.json", STRICT)
    with pytest.raises(InputError, match="unknown timeline format 'xml'"):
        output_for("timeline", tmp_path / "a.csv", COLUMNS, format="xml")


def test_where_a_format_may_go(tmp_path):
    with pytest.raises(InputError) as table:
        output_for("timeline", tmp_path / "a.csv", COLUMNS, format="table")
    assert str(table.value) == "format='table' is for the terminal; write csv, json or parquet"
    assert table.value.spelled(flag) == (
        "--format table is for the terminal; write csv, json or parquet"
    )
    assert output_for("timeline", STDOUT, COLUMNS, format="table").format == "table"  # a pipe
    with pytest.raises(InputError) as binary:
        output_for("timeline", STDOUT, STRICT, format="parquet", argument="output", terminal=True)
    assert binary.value.spelled(flag) == (
        "Parquet is binary: write it with --output FILE.parquet or a pipe"
    )
    assert output_for("timeline", STDOUT, STRICT, format="parquet").format == "parquet"
    with pytest.raises(InputError) as mismatch:
        output_for("tuning", tmp_path / "t.toml", TUNING, format="json")
    assert mismatch.value.spelled(flag).startswith("--format json does not match the suffix")
    assert output_for("tuning", tmp_path / "t.cfg", TUNING, format="json").format == "json"


def test_files_are_checked_together(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("time,v\n")
    a = output_for("timeline", tmp_path / "a.csv", COLUMNS)
    with pytest.raises(InputError, match="the timeline file .* is the input"):
        plan_files([output_for("timeline", log, COLUMNS)], inputs=[log, STDOUT], overwrite=True)
    with pytest.raises(InputError, match="the extrema and timeline files are both"):
        plan_files([a, output_for("extrema", tmp_path / "." / "a.csv", COLUMNS)])
    with pytest.raises(InputError, match="both go to standard output"):
        plan_files([output_for("a", STDOUT, COLUMNS), output_for("b", STDOUT, COLUMNS)])
    with pytest.raises(InputError, match="does not exist"):
        plan_files([output_for("plot", tmp_path / "no" / "p.png", FIGURE)])
    with pytest.raises(InputError) as exists:
        plan_files([output_for("timeline", log, COLUMNS)])
    assert "--force" in exists.value.spelled(flag)
    plan = plan_files([a, None, output_for("plot", tmp_path / "p.png", FIGURE)], inputs=[log])
    assert isinstance(plan, Plan) and all(out.path is not None for out in plan.outputs)
    assert plan.files() == {"timeline": tmp_path / "a.csv", "plot": tmp_path / "p.png"}
    assert "plot" in plan and "extrema" not in plan and plan.get("extrema") is None


def test_all_files_or_none(tmp_path):
    plan = plan_files(
        [
            output_for("timeline", tmp_path / "a.csv", COLUMNS),
            output_for("report", tmp_path / "r.txt", COLUMNS, format="csv"),
            output_for("summary", STDOUT, COLUMNS),
        ]
    )

    def fail(path):
        path.write_text("half")
        raise RuntimeError("the work failed half-way")

    with pytest.raises(RuntimeError):
        plan.write({"timeline": lambda p: p.write_text("t"), "report": fail})
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    with pytest.raises(KeyError, match="report"):
        plan.write({"timeline": lambda p: p.write_text("t")})
    written = plan.write(
        {
            "timeline": lambda p: p.write_text("t"),
            "report": lambda p: p.write_text("r"),
            "unused": lambda p: 1 / 0,
        }
    )
    assert written == [tmp_path / "a.csv", tmp_path / "r.txt"]
    assert (tmp_path / "a.csv").read_text() == "t" and (tmp_path / "r.txt").read_text() == "r"
    assert [out for out in plan.outputs if out.path is None] == [plan["summary"]]


def test_stdout_dash_name_and_format_argument(tmp_path):
    assert output_for("report", None, REPORT, format="table").path is None
    dash = output_for("report", "-", REPORT, format="json", dash=False)
    assert dash.path is not None and dash.name == "-"
    assert output_for("plot", "./p.png", FIGURE).name == "./p.png"
    assert output_for("a", STDOUT, COLUMNS).name == STDOUT
    with pytest.raises(InputError, match="the suffix '.none.' is not a figure format"):
        output_for("plot", "-", FIGURE, dash=False)
    with pytest.raises(InputError, match="not a tuning format"):
        output_for("tuning", tmp_path / "t.png", TUNING)
    with pytest.raises(InputError) as mismatch:
        output_for("output", "t.json", TUNING, format="toml", format_argument="fmt")
    assert str(mismatch.value).startswith("fmt='toml' does not match the suffix of 't.json'")


def test_clash_message_and_checks_in_order(tmp_path):
    (tmp_path / "a.csv").write_text("")
    with pytest.raises(InputError, match="^same: timeline then plot$"):
        plan_files(
            [
                output_for("timeline", tmp_path / "x.csv", COLUMNS),
                output_for("plot", tmp_path / "x.csv", COLUMNS),
            ],
            clash=lambda first, later: f"same: {first.role} then {later.role}",
        )

    def outputs():
        yield output_for("timeline", tmp_path / "a.csv", COLUMNS)
        yield output_for("plot", tmp_path / "a.txt", FIGURE)  # never decided

    with pytest.raises(InputError, match="already exists"):
        plan_files(outputs())
