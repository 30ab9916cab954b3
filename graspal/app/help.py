"""What ``graspal --help`` says: the subcommands, the config groups, and every option of the run with its
value and description.

Options are read from the schemas, never from source comments: the root config's fields (graspal.app.config),
each stage's Config, and for each plugin group the Config of the option chosen in it (graspal.core.options).
Light on purpose: ``graspal <subcommand> --help`` reads :data:`SUBCOMMANDS` without Hydra or torch.
"""

from __future__ import annotations

import dataclasses
import difflib
import typing
from typing import Any, Iterable, Mapping

import yaml

from graspal.core.options import PluginOption, help_of


def _value(value: Any) -> str:
    text = yaml.safe_dump(value, default_flow_style=True, width=10_000, allow_unicode=True).strip()
    return text[:-4].strip() if text.endswith("...") else text


def _line(indent: str, key: str, value: str, note: str) -> str:
    return f"{indent}{key}:{' ' + value if value else ''}{'  # ' + note if note else ''}"


def section(schema: type, values: Mapping[str, Any], indent: str = "") -> list[str]:
    """One line per option of ``schema`` (a dataclass) with its value from ``values`` and its description."""
    hints = typing.get_type_hints(schema)
    out: list[str] = []
    for f in dataclasses.fields(schema):  # type: ignore[arg-type]
        if f.name not in values:
            continue
        value, nested = values[f.name], hints.get(f.name)
        if dataclasses.is_dataclass(nested) and isinstance(value, Mapping):
            out.append(_line(indent, f.name, "", help_of(f)))
            out += section(nested, value, indent + "  ")  # type: ignore[arg-type]
        elif isinstance(value, Mapping) and value:  # a group's node of no schema (trainer, logger): one line each
            out.append(_line(indent, f.name, "", help_of(f)))
            out += [_line(indent + "  ", k, _value(v), "") for k, v in value.items()]
        else:
            out.append(_line(indent, f.name, _value(value), help_of(f)))
    out += [_line(indent, key, _value(values[key]), "") for key in values
            if key not in {f.name for f in dataclasses.fields(schema)}]  # type: ignore[arg-type]
    return out


def plugin_section(group: str, node: Mapping[str, Any] | None, choice: str | None,
                   options: Iterable[PluginOption]) -> list[str]:
    """The plugin group's lines: the chosen option and its description, then its class's options."""
    if node is None:
        names = "|".join(sorted(o.name for o in options if o.group == group))
        return [_line("", group, "null", f"none chosen: {group}=<{names}>, or +{group}=<{names}> where it is absent")]
    by_target = {o.target: o for o in options if o.group == group}
    chosen = next((o for o in options if o.group == group and o.name == choice), None)
    if chosen is None or chosen.target != node.get("_target_"):  # a node whose _target_ the command changed
        chosen = by_target.get(str(node.get("_target_")))
    values = {k: v for k, v in node.items() if k != "_target_"}
    if chosen is None:
        return [_line("", group, "", f"_target_: {node.get('_target_')}"),
                *(_line("  ", k, _value(v), "") for k, v in values.items())]
    return [_line("", group, "", f"{choice or chosen.name}: {chosen.help}"),
            _line("  ", "_target_", str(node.get("_target_")), "the plugin class"),
            *section(chosen.config, values, "  ")]


def options_text(root: type, cfg: Mapping[str, Any], choices: Mapping[str, Any], groups: Iterable[str],
                 options: Iterable[PluginOption]) -> str:
    """Every option of the composed ``cfg`` (a plain mapping, no ``hydra`` key), as commented yaml."""
    options = list(options)
    plugin_groups = set(groups)
    top = {k: v for k, v in cfg.items() if k not in plugin_groups}
    lines = section(root, top)
    for group in (g for g in groups if g in cfg):
        lines += plugin_section(group, cfg[group], choices.get(group), options)
    return "\n".join(lines)


def plugins_text(options: Iterable[PluginOption]) -> str:
    """One line per plugin option: ``group=name`` and what choosing it means."""
    options = list(options)
    width = max(len(f"{o.group}={o.name}") for o in options)
    return "\n".join(f"{f'{o.group}={o.name}':<{width}}  {o.help}" for o in options)


@dataclasses.dataclass(frozen=True)
class Subcommand:
    """A `graspal <name> …` command beside the Hydra app: its module (with ``main(argv) -> int``), usage and
    what it does."""

    module: str
    usage: str
    summary: str


SUBCOMMANDS = {
    "report": Subcommand("graspal.app.commands.report", "DIR [DIR ...]", "tables, curves and significance over runs or sweeps"),
    "evaluate": Subcommand("graspal.app.commands.evaluate", "TRAINED NOVEL",
                           "a trained network on another run's novel-object trials"),
    "learnability": Subcommand("graspal.app.commands.learnability", "RUN", "how learnable a collected run's labels are"),
}


def subcommands_text() -> str:
    """One line per subcommand: its usage and what it does."""
    usages = {name: f"graspal {name} {sub.usage}" for name, sub in SUBCOMMANDS.items()}
    width = max(map(len, usages.values()))
    return "\n".join(f"  {usages[name]:<{width}}  {sub.summary}" for name, sub in SUBCOMMANDS.items())


def not_a_subcommand(word: str) -> str:
    """What to say of a first argument that is neither a subcommand nor an override (``graspal reprot``)."""
    close = difflib.get_close_matches(word, SUBCOMMANDS, n=1, cutoff=0.6)
    hint = f"did you mean {close[0]!r}?" if close else f"expected one of {', '.join(SUBCOMMANDS)} or key=value overrides"
    return f"{word!r} is neither a subcommand nor an override (key=value); {hint}"


def groups_text(groups: Mapping[str, Iterable[str]]) -> str:
    """Hydra's ``$APP_CONFIG_GROUPS``: ``group: option, option`` per config group, sorted."""
    return "\n".join(f"{group}: {', '.join(sorted(options))}" for group, options in sorted(groups.items()))
