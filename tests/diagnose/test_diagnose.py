"""The closing loop on data with an undeclared effect (examples/diagnose), end to end.

For each synthetic set, `demcal diagnose` must: detect a misfit above noise when an effect is
hidden, rank the hidden effect first, add it, recover its parameter within the reported
interval and bring every observable within noise; with no hidden effect it must report no
significant misfit and add nothing. What was hidden is read from the synth job that made the
data (examples/diagnose/synth-*.json), or for the set made by LIGGGHTS (data-peer.json) from
the record its generator wrote (examples/diagnose/peer/hidden.json); the diagnosis only ever
sees the data file.
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.abspath(os.environ.get("DEMCAL_BIN", os.path.join(ROOT, "build", "demcal")))
EXAMPLES = os.path.join(ROOT, "examples", "diagnose")


def load(path):
    with open(path) as f:
        return json.load(f)


def diagnose(name, out):
    subprocess.run([BIN, "diagnose", os.path.join(EXAMPLES, f"diagnose-{name}.json"), "--out", out, "--quiet"],
                   check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    return load(os.path.join(out, "diagnosis.json"))


class Diagnose(unittest.TestCase):
    def check_hidden(self, name, hidden):
        data_text = open(os.path.join(EXAMPLES, f"data-{name}.json")).read()
        self.assertNotIn(hidden["effect"].split(":")[0], data_text, "the data must not name the hidden effect")
        with tempfile.TemporaryDirectory() as out:
            d = diagnose(name, out)
        print(json.dumps({"set": name, "declared": d["declared"], "added": d["added"], "after": d["after"],
                          "ranking": [(c["effect"], round(c["delta_bic"], 2)) for c in d["ranking"]],
                          "runs": d["runs"]}, indent=1))
        self.assertTrue(d["misfit"], "a hidden effect must show as a misfit above noise")
        self.assertLess(d["declared"]["p_value"], 0.05)
        self.assertEqual(d["ranking"][0]["effect"], hidden["effect"])
        self.assertIsNotNone(d["added"])
        self.assertEqual(d["added"]["effect"], hidden["effect"])
        lo, hi = d["added"]["interval"]
        self.assertLessEqual(lo, hidden["value"])
        self.assertGreaterEqual(hi, hidden["value"])
        self.assertTrue(d["after"]["within_noise"])
        for row in d["observables"]:
            self.assertLessEqual(abs(row["after_z"]), d["threshold_z"], row)
        self.assertGreaterEqual(d["after"]["p_value"], 0.05)

    def test_hidden_cohesion(self):
        self.check_hidden("cohesion", load(os.path.join(EXAMPLES, "synth-cohesion.json"))["hidden"])

    def test_hidden_wall_rolling_friction(self):
        self.check_hidden("wall", load(os.path.join(EXAMPLES, "synth-wall.json"))["hidden"])

    def test_hidden_effect_from_liggghts(self):
        """The same on piles of another engine (examples/diagnose/peer: LIGGGHTS-PUBLIC 3.8)."""
        self.check_hidden("peer", load(os.path.join(EXAMPLES, "peer", "hidden.json")))

    def test_no_hidden_effect_adds_nothing(self):
        self.assertNotIn("hidden", load(os.path.join(EXAMPLES, "synth-none.json")))
        with tempfile.TemporaryDirectory() as out:
            d = diagnose("none", out)
        print(json.dumps({"set": "none", "declared": d["declared"], "runs": d["runs"]}, indent=1))
        self.assertFalse(d["misfit"])
        self.assertGreaterEqual(d["declared"]["p_value"], 0.05)
        self.assertIsNone(d["added"])
        for row in d["observables"]:
            self.assertEqual(row["before"], row["after"])


class Synth(unittest.TestCase):
    def test_the_example_data_are_what_synth_makes(self):
        """Reproducible: the committed data set is regenerated bit for bit from its synth job."""
        with tempfile.TemporaryDirectory() as out:
            path = os.path.join(out, "data.json")
            subprocess.run([BIN, "synth", os.path.join(EXAMPLES, "synth-wall.json"), "--out", path, "--quiet"],
                           check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
            self.assertEqual(open(path).read(), open(os.path.join(EXAMPLES, "data-wall.json")).read())


if __name__ == "__main__":
    unittest.main()
