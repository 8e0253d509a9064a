"""Uploaded generator ids are per owner, on SQLite and PostgreSQL: another owner's private
generator takes no part in an upload or a look-up, so its id is never revealed."""

from __future__ import annotations

from pathlib import Path

from quizgen.bank import service as svc
from tests.integration.conftest import Api

YAML_GEN = Path(svc.__file__).parent.parent / "generators" / "yaml" / "sho-period.yaml"


def source(gen_id: str, title: str) -> str:
    text = YAML_GEN.read_text().replace("id: oscillator.period-declarative", f"id: {gen_id}")
    text = text.replace("aliases: [yaml.sho-period]\n", "")
    lines = text.splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("title:"))
    lines[k] = f"title: {title}"
    return "\n".join(lines) + "\n"


def test_an_id_held_privately_by_another_owner_answers_as_a_free_one(api: Api) -> None:
    c = api.client
    free = c.post("/v1/generators", headers=api.h("olga"),
                  json={"source": source("lab.free", "Olga free")})
    assert free.status_code == 201, free.text
    mine = c.post("/v1/generators", headers=api.h("alice"),
                  json={"source": source("lab.period", "Alice period")})
    assert mine.status_code == 201, mine.text
    assert c.get("/v1/generators/lab.period", headers=api.h("olga")).status_code == 404
    theirs = c.post("/v1/generators", headers=api.h("olga"),
                    json={"source": source("lab.period", "Olga period")})
    assert theirs.status_code == free.status_code, theirs.text  # no sign of Alice's
    for who, title in (("alice", "Alice period"), ("olga", "Olga period")):
        got = c.get("/v1/generators/lab.period", headers=api.h(who))
        assert got.status_code == 200 and got.json()["title"] == title, got.text
        listed = [g["title"] for g in c.get("/v1/generators", headers=api.h(who)).json()[
            "generators"] if g["id"] == "lab.period"]
        assert listed == [title]
    again = c.post("/v1/generators", headers=api.h("olga"),
                   json={"source": source("lab.period", "Olga again")})
    assert again.status_code == 409  # an id is still unique among one owner's generators
    assert c.delete("/v1/generators/lab.period", headers=api.h("olga")).status_code == 204
    assert c.get("/v1/generators/lab.period", headers=api.h("olga")).status_code == 404
    got = c.get("/v1/generators/lab.period", headers=api.h("alice"))
    assert got.status_code == 200 and got.json()["title"] == "Alice period"
