"""``quizgen generators list|check`` and ``quizgen generate``: parametric question generators."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from quizgen.cli._common import cli_errors, emit_json, fail, info

generators_app = typer.Typer(help="List and stress-check the parametric generators.",
                             no_args_is_help=True)


def _item_json(item: Any) -> dict[str, Any]:
    """``item_to_json_dict`` plus the figure dumped with its defaults: ``exclude_defaults``
    would drop each primitive's ``kind`` discriminator and the JSON would no longer parse."""
    from quizgen.domain import item_to_json_dict

    data = item_to_json_dict(item)
    if item.figure is not None:
        data["figure"] = item.figure.model_dump(mode="json")
    return data


def _parse_param(text: str) -> tuple[str, Any]:
    name, sep, raw = text.partition("=")
    if not sep or not name.strip():
        fail(f"--param expects name=value, got {text!r}")
    raw = raw.strip()
    value: Any
    try:
        value = int(raw)
    except ValueError:
        try:
            value = float(raw)
        except ValueError:
            value = raw
    return name.strip(), value


@generators_app.command("list")
@cli_errors
def list_cmd(
    as_json: Annotated[bool, typer.Option("--json", help="One JSON array on stdout.")] = False,
) -> None:
    """List every registered generator (Python and YAML)."""
    from quizgen.generators.registry import list_generators

    gens = list_generators()
    if as_json:
        emit_json([
            {k: g.info()[k] for k in ("id", "version", "title", "topic", "params", "forms")}
            for g in gens
        ])
        return
    width = max((len(g.id) for g in gens), default=10)
    for g in gens:
        typer.echo(f"{g.id:<{width}}  v{g.version}  {','.join(g.forms):<12} {g.topic}  {g.title}")


@generators_app.command("check")
@cli_errors
def check_cmd(
    ids: Annotated[list[str] | None, typer.Argument(help="Generator ids (default: all).")] = None,
    seeds: Annotated[int, typer.Option("--seeds", min=1, max=100_000)] = 1000,
    as_json: Annotated[bool, typer.Option("--json", help="JSON summary on stdout.")] = False,
) -> None:
    """Run generators over many seeds per form; exit 1 on any failure."""
    from rich.console import Console
    from rich.progress import Progress

    from quizgen.generators.qa import check_generator
    from quizgen.generators.registry import get_generator, list_generators

    gens = [get_generator(i) for i in ids] if ids else list_generators()
    total = sum(len(g.forms) for g in gens) * seeds
    results = []
    console = Console(stderr=True)
    with Progress(console=console, transient=True) as progress:
        task = progress.add_task("checking", total=total)
        for g in gens:
            progress.update(task, description=g.id)
            results.extend(check_generator(
                g, seeds, progress=lambda n: progress.advance(task, n)))
    ok = all(r.ok for r in results)
    if as_json:
        emit_json({"ok": ok, "seeds": seeds, "results": [r.as_dict() for r in results]})
    else:
        for r in results:
            status = "ok " if r.ok else "FAIL"
            p = "" if r.chi2_p is None else f" χ² p={r.chi2_p:.3f}"
            typer.echo(f"{status} {r.generator:<40} {r.form:<8} {r.seeds} seeds "
                       f"{r.seconds:6.2f} s{p}")
            for f in r.failures:
                typer.echo(f"     {f}")
        typer.echo(f"{sum(r.ok for r in results)}/{len(results)} generator forms passed")
    if not ok:
        info("generators check failed")
        raise typer.Exit(1)


@cli_errors
def generate_cmd(
    gen_id: Annotated[str, typer.Argument(metavar="ID", help="Generator id.")],
    seed: Annotated[int, typer.Option("--seed", min=0)] = 0,
    count: Annotated[int, typer.Option("--count", min=0, max=10_000)] = 1,
    form: Annotated[str, typer.Option("--as", help="mcq (default) or numeric.")] = "mcq",
    param: Annotated[list[str] | None, typer.Option("--param", help="name=value (repeatable).")] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="The items as one JSON array (native model) on stdout.")
    ] = False,
) -> None:
    """Generate COUNT variants; variant k is seeded from (SEED, k), so output is a prefix-stable array."""
    from quizgen.generators.registry import generate_variants

    if form not in ("mcq", "numeric"):
        fail("--as must be 'mcq' or 'numeric'")
    params = dict(_parse_param(p) for p in (param or []))
    items = generate_variants(gen_id, seed, count, form, params or None)  # type: ignore[arg-type]
    if as_json:
        emit_json([_item_json(it) for it in items])
    else:
        for n, item in enumerate(items, start=1):
            typer.echo(describe_variant(n, item))


def describe_variant(n: int, item: Any) -> str:
    """A variant for a reader: its seed and index, the stem, the options (key starred) or the
    answer, and the parameters drawn, with TeX turned into Unicode."""
    from quizgen.render.texplain import markup_to_unicode

    def flat(text: str) -> str:
        return " ".join(markup_to_unicode(text).split())

    v = item.variant
    head = f"{n}. {item.id}"
    if v is not None:
        head += f"  (seed {v.seed}, index {v.index})"
    lines = [head, f"   {flat(item.stem)}"]
    options = getattr(item, "options", None)
    if options:
        for k, opt in enumerate(options):
            mark = "*" if opt.correct else " "
            lines.append(f"   {mark}({chr(ord('a') + k)}) {flat(opt.text)}")
    elif item.type == "numeric":
        a = item.answer
        tol = a.tolerance()
        unit = f" {a.unit}" if a.unit else ""
        lines.append(f"   answer: {a.value:.6g}{unit}" + (f" ± {tol:.3g}" if tol else ""))
    if v is not None and v.params:
        lines.append("   params: " + ", ".join(f"{k}={val}" for k, val in v.params.items()))
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    """Add ``generators`` (list, check) and ``generate`` to the root app."""
    app.add_typer(generators_app, name="generators")
    app.command("generate")(generate_cmd)
