"""MkDocs hook (mkdocs.yml `hooks:`): the site's generated pages, built from the code and the README.

Pages made at build time, never committed, so they cannot drift from their sources:

- `index.md`: README.md, with its links to docs/ files made relative to the site, its env
  headings linked to the env pages and a gallery of the env frames after the env table;
- `envs/<Name>-v0.md`: one per env in `envs.ENVIRONMENTS`: the env's rendered frame
  (docs/img, made by docs/render_frames.py), its spaces, its class docstring as it is (the
  tables are already markdown), its scenarios (the README's table and `SCENARIOS`) and its
  baselines (`baselines.BASELINES`: name, class, first sentence of the docstring);
- `baselines.md`: every baseline of the registry, the controller protocol and the README's
  Baselines section;
- `cli.md`: the README's train.py, evaluate.py and leaderboard.py sections and their `--help` output.

On every page (the hand-written docs/*.md too), a relative link to a repository file outside
docs/ (a page of the site cannot link to it) is turned into its text; a link to README.md
goes to the home page. Links that resolve to nothing are left alone, so `--strict` reports them.
Bracketed text followed by a parenthesis with blanks in it (`½[…](1 + DF)`) stays text, as on
GitHub (CommonMark), where Python-Markdown would make a link of it.
"""

from __future__ import annotations

import importlib
import inspect
import json
import logging
import os
import posixpath
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

log = logging.getLogger("mkdocs.hooks.gen_pages")

ROOT = Path(__file__).resolve().parents[1]
#: The docs folder (mkdocs.yml's docs_dir, set when the build starts).
DOCS = ROOT / "docs"
IMG = "img"
#: Width of the captured `--help` output (argparse reads COLUMNS).
HELP_COLUMNS = 100

_LINK = re.compile(r"(!?)\[((?:[^\[\]]|\[[^\[\]]*\])*)\]\(([^()\s]+)((?:\s+\"[^\"]*\")?)\)")
_FENCE = re.compile(r"^(```|~~~)", re.MULTILINE)
_SENTENCE_END = re.compile(r"(?<=[a-z0-9)\]`])\.\s+(?=[A-Z`(])")


def _project() -> None:
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))


# ---------------------------------------------------------------------------------------------
# Markdown helpers


def _outside_fences(text: str, fn: Any) -> str:
    """Apply fn to the parts of `text` outside fenced code blocks."""
    parts = re.split(r"(^(?:```|~~~).*?^(?:```|~~~)[^\n]*$)", text, flags=re.MULTILINE | re.DOTALL)
    return "".join(part if i % 2 else fn(part) for i, part in enumerate(parts))


def _outside_code(text: str, fn: Any) -> str:
    """Apply fn to the parts of `text` outside fenced code blocks and inline code spans."""

    def prose(part: str) -> str:
        pieces = re.split(r"((`+)[^`].*?\2)", part, flags=re.DOTALL)
        # re.split with two groups yields [text, span, backticks, text, ...].
        return "".join(fn(p) if i % 3 == 0 else (p if i % 3 == 1 else "") for i, p in enumerate(pieces))

    return _outside_fences(text, prose)


def commonmark_brackets(markdown: str) -> str:
    """Escape `](` where what follows is no CommonMark link destination (it has blanks and is
    neither `<…>` nor `url "title"`), e.g. the formula `½[…](1 + DF)`: GitHub shows such text as
    it is, Python-Markdown would make a link of it (and --strict an unrecognised-link warning)."""

    def one(m: re.Match[str]) -> str:
        inner = m[1]
        if not re.search(r"\s", inner) or inner.startswith("<") or re.fullmatch(r"\S+\s+\"[^\"]*\"", inner):
            return m[0]
        return "\\](" + inner + ")"

    return _outside_code(markdown, lambda s: re.sub(r"\]\(([^()]*)\)", one, s))


def sections(markdown: str) -> list[tuple[str, int, int]]:
    """(heading line, start, end) of every ATX heading outside fences; end: the next heading
    of the same or a higher level."""
    heads: list[tuple[int, str, int]] = []
    in_fence = False
    pos = 0
    for line in markdown.splitlines(keepends=True):
        if _FENCE.match(line):
            in_fence = not in_fence
        elif not in_fence and re.match(r"#{1,6} ", line):
            heads.append((len(line) - len(line.lstrip("#")), line.rstrip("\n"), pos))
        pos += len(line)
    out = []
    for k, (level, line, start) in enumerate(heads):
        end = next((s for lv, _, s in heads[k + 1 :] if lv <= level), len(markdown))
        out.append((line, start, end))
    return out


def section(markdown: str, heading_prefix: str, body_only: bool = False) -> str | None:
    """The section whose heading starts with `heading_prefix` (e.g. '## Training'), or None."""
    for line, start, end in sections(markdown):
        if line.startswith(heading_prefix):
            text = markdown[start:end]
            return text.split("\n", 1)[1] if body_only else text
    return None


def demote(markdown: str, levels: int) -> str:
    """Shift every heading (outside fences) down by `levels`."""
    return _outside_fences(
        markdown,
        lambda s: re.sub(r"^(#{1,6}) ", lambda m: "#" * min(6, len(m[1]) + levels) + " ", s, flags=re.MULTILINE),
    )


def rewrite_links(markdown: str, source_dir: Path, page_uri: str) -> str:
    """Rewrite the relative links of markdown read from `source_dir` for the site page `page_uri`:
    a docs/ file → its path relative to the page, README.md → the home page, another existing
    repository file → its text (the site cannot serve it); others are left for --strict."""
    page_dir = posixpath.dirname(page_uri)

    def one(m: re.Match[str]) -> str:
        bang, text, target, title = m.groups()
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith(("#", "/")):
            return m[0]
        path, _, anchor = target.partition("#")
        resolved = (source_dir / path).resolve()
        try:
            in_docs = resolved.relative_to(DOCS).as_posix()
        except ValueError:
            in_docs = None
        if resolved == ROOT / "README.md":
            in_docs = "index.md"
        if in_docs is not None and (in_docs == "index.md" or resolved.exists()):
            new = posixpath.relpath(in_docs, page_dir or ".") + (f"#{anchor}" if anchor else "")
            return f"{bang}[{text}]({new}{title})"
        if resolved.exists() and not bang:
            return text
        return m[0]

    return _outside_fences(markdown, lambda s: _LINK.sub(one, s))


def first_sentence(doc: str | None) -> str:
    """The first sentence of a docstring's first paragraph, on one line."""
    paragraph = inspect.cleandoc(doc or "").split("\n\n", 1)[0]
    text = " ".join(paragraph.split())
    return _SENTENCE_END.split(text, 1)[0].rstrip(".") + "." if text else ""


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


# ---------------------------------------------------------------------------------------------
# Sources


def env_name(env_id: str) -> str:
    return env_id.split("/")[-1]


def env_page(env_id: str) -> str:
    return f"envs/{env_name(env_id)}.md"


def env_class(env_id: str) -> tuple[Any, type]:
    import envs

    module_name, class_name = envs.ENVIRONMENTS[env_id][0].split(":")
    module = importlib.import_module(module_name)
    return module, getattr(module, class_name)


def env_summary(env_id: str) -> str:
    module, _ = env_class(env_id)
    text = " ".join(inspect.cleandoc(module.__doc__ or "").split("\n\n", 1)[0].split())
    text = text.split(": ", 1)[1] if text.startswith(env_id + ":") else text
    return text[:1].upper() + text[1:]


def frames_info() -> dict[str, dict[str, Any]]:
    path = DOCS / IMG / "frames.json"
    return json.loads(path.read_text()) if path.exists() else {}


def readme() -> str:
    return (ROOT / "README.md").read_text(encoding="utf-8")


def space_text(space: Any) -> str:
    """`Box(-1.0, 1.0, (2,), float32)`-like, without the bound arrays of a long Box."""
    from gymnasium import spaces

    if isinstance(space, spaces.Box):
        low, high = space.low.flat[0], space.high.flat[0]
        uniform = (space.low == low).all() and (space.high == high).all()
        if uniform:
            return f"`Box({low:g}, {high:g}, {space.shape}, {space.dtype})`"
        return f"`Box(low, high, {space.shape}, {space.dtype})`, bounds per entry below"
    return f"`{space}`"


# ---------------------------------------------------------------------------------------------
# Pages


def home_page() -> str:
    import envs

    text = rewrite_links(readme(), ROOT, "index.md")
    for env_id in envs.ENVIRONMENTS:
        heading = rf"^(#+) {re.escape(env_id)}\s*$"
        text = re.sub(heading, rf"\1 [{env_id}]({env_page(env_id)})", text, flags=re.MULTILINE)
    gallery = ["", '<div class="grid cards" markdown>', ""]
    for env_id in envs.ENVIRONMENTS:
        image = f"{IMG}/{env_name(env_id)}.png"
        if (DOCS / image).exists():
            gallery.append(f"-   [![{env_id}]({image})]({env_page(env_id)})")
            gallery.append("")
            gallery.append(f"    **[{env_id}]({env_page(env_id)})**: {env_summary(env_id)}")
            gallery.append("")
    gallery += ["</div>", ""]
    # After the first table (the env table), before the next heading.
    first_heading = next((start for line, start, _ in sections(text) if line.startswith("## ")), None)
    if first_heading is not None and len(gallery) > 6:
        text = text[:first_heading] + "\n".join(gallery) + "\n" + text[first_heading:]
    return text


def baselines_table(env_id: str) -> str:
    from baselines import BASELINES

    rows = ["| name | class | what | privileged | in `all` |", "|---|---|---|---|---|"]
    for name, cls in BASELINES.get(env_id, {}).items():
        rows.append(
            f"| `{name}` | `{cls.__module__}.{cls.__qualname__}` | {_cell(first_sentence(cls.__doc__))} "
            f"| {'yes' if getattr(cls, 'privileged', False) else 'no'} "
            f"| {'yes' if getattr(cls, 'listed', True) else 'no'} |"
        )
    return "\n".join(rows) + "\n"


def scenarios_block(env_id: str, module: Any) -> str:
    out = []
    readme_section = section(readme(), f"### {env_id}")
    if readme_section:
        table = re.search(r"^\| scenario \|.*?(?=\n(?!\|)|\Z)", readme_section, flags=re.MULTILINE | re.DOTALL)
        if table:
            out += ["From the README:", "", rewrite_links(table[0], ROOT, env_page(env_id)), ""]
    scenarios = getattr(module, "SCENARIOS", {})
    if scenarios:
        out += [
            f"The keywords each scenario sets (`{module.__name__}.SCENARIOS`, over the defaults of "
            "the Arguments table; keywords you pass override them):",
            "",
            "| scenario | keywords |",
            "|---|---|",
        ]
        for name, kwargs in scenarios.items():
            cell = ", ".join(f"`{k}={v!r}`".replace("|", "\\|") for k, v in kwargs.items()) or "the defaults"
            out.append(f"| `{name}` | {cell} |")
        out.append("")
    return "\n".join(out)


def env_doc_page(env_id: str) -> str:
    import gymnasium as gym

    module, cls = env_class(env_id)
    page = env_page(env_id)
    out = [f"# {env_id}", "", env_summary(env_id), ""]
    image = DOCS / IMG / f"{env_name(env_id)}.png"
    if image.exists():
        info = frames_info().get(env_id, {})
        caption = f'`render_mode="rgb_array"` frame of {env_id}'
        if info:
            kwargs = ", ".join(f"{k}={v!r}" for k, v in info.get("env_kwargs", {}).items())
            caption += f" (`{kwargs}`)" if kwargs else ""
            caption += (
                f", seed {info['seed']}, after {info['steps']} steps ({info['time']:.2f} s) "
                f"of the `{info['baseline']}` baseline"
            )
        out += [f"![{env_id}](../{IMG}/{image.name})", "", f"*{caption} (docs/render_frames.py).*", ""]
    else:
        log.warning("%s: no frame %s (run docs/render_frames.py)", env_id, image.relative_to(ROOT))
    env = gym.make(env_id)
    try:
        action, observation = env.action_space, env.observation_space
    finally:
        env.close()
    _, vector_entry = __import__("envs").ENVIRONMENTS[env_id]
    out += [
        "| Property | Value |",
        "|---|---|",
        f"| Action space | {space_text(action)} (default keywords) |",
        f"| Observation space | {space_text(observation)} (default keywords) |",
        f'| Make | `gym.make("{env_id}")` after `import envs` |',
        f'| Vector env | `gym.make_vec("{env_id}", num_envs=N, vectorization_mode="vector_entry_point")` |',
        f"| Classes | `{cls.__module__}.{cls.__qualname__}`, `{vector_entry.replace(':', '.')}` |",
        f"| Scenarios | {', '.join(f'`{s}`' for s in getattr(module, 'SCENARIOS', {})) or '–'} |",
        "",
    ]
    docstring = inspect.cleandoc(cls.__doc__ or "")
    out += [rewrite_links(docstring, (ROOT / module.__name__.replace(".", "/")).parent, page).rstrip(), ""]
    out += ["## Scenarios", "", scenarios_block(env_id, module)]
    out += [
        "## Baselines",
        "",
        f"From `baselines.BASELINES` (run with `python evaluate.py --env {env_id} --controllers NAME`; "
        "details on the [baselines page](../baselines.md)):",
        "",
        baselines_table(env_id),
    ]
    return "\n".join(out)


def baselines_page() -> str:
    import envs
    from baselines import base

    out = ["# Baselines", ""]
    out += [
        "The studies' hand-coded controllers, batched behind one protocol. "
        "`python evaluate.py --env ID --controllers all` scores an env's listed baselines "
        "against each other and the physical limit on the same episodes ([command line](cli.md)).",
        "",
        "## The protocol",
        "",
        demote(rewrite_links(inspect.cleandoc(base.__doc__ or ""), ROOT / "baselines", "baselines.md"), 2),
        "",
        "## The registry",
        "",
    ]
    for env_id in envs.ENVIRONMENTS:
        out += [f"### [{env_id}]({env_page(env_id)})", "", baselines_table(env_id)]
    readme_section = section(readme(), "## Baselines", body_only=True)
    if readme_section is None:
        log.warning("README.md has no '## Baselines' section")
    else:
        out += [
            "## What each does",
            "",
            "From the README:",
            "",
            demote(rewrite_links(readme_section, ROOT, "baselines.md"), 1),
        ]
    return "\n".join(out)


def help_text(script: str) -> str:
    env = {**os.environ, "COLUMNS": str(HELP_COLUMNS), "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1")}
    result = subprocess.run(
        [sys.executable, script, "--help"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120
    )
    if result.returncode != 0:
        log.warning("python %s --help failed (%d): %s", script, result.returncode, result.stderr.strip()[-500:])
    return result.stdout.rstrip()


def cli_page() -> str:
    text = readme()
    out = [
        "# Command line",
        "",
        "Three scripts: `train.py` trains an agent and scores it, `evaluate.py` scores baselines and "
        "trained agents on the same seeded episodes, `leaderboard.py` runs whole campaigns of them. The "
        "`--help` texts below are captured when the site is built.",
        "",
    ]
    for prefix, script in (
        ("## Training", "train.py"),
        ("## Scoring", "evaluate.py"),
        ("## Leaderboard", "leaderboard.py"),
    ):
        readme_section = section(text, prefix)
        if readme_section is None:
            log.warning("README.md has no '%s' section", prefix)
            out += [f"## `{script}`", ""]
        else:
            out += [rewrite_links(readme_section, ROOT, "cli.md").rstrip(), ""]
        out += [f"### `python {script} --help`", "", "```text", help_text(script), "```", ""]
    return "\n".join(out)


# ---------------------------------------------------------------------------------------------
# MkDocs events


def on_config(config: Any) -> Any:
    global DOCS
    DOCS = Path(config["docs_dir"]).resolve()
    return config


def on_files(files: Files, config: Any) -> Files:
    _project()
    os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")
    import envs

    pages = {"index.md": home_page(), "baselines.md": baselines_page(), "cli.md": cli_page()}
    for env_id in envs.ENVIRONMENTS:
        pages[env_page(env_id)] = env_doc_page(env_id)
    for uri, content in pages.items():
        existing = files.get_file_from_path(uri)
        if existing is not None:
            log.warning("docs/%s exists but is generated; the generated page replaces it", uri)
            files.remove(existing)
        files.append(File.generated(config, uri, content=content))
    return files


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files) -> str:
    markdown = commonmark_brackets(markdown)
    if page.file.generated_by is not None:
        return markdown
    source = Path(page.file.abs_src_path).parent if page.file.abs_src_path else DOCS
    return rewrite_links(markdown, source, page.file.src_uri)
