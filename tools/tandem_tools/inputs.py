"""YAML fields that name their file and path when wrong, in the wording of
description/src/yaml.cpp: "FILE: field 'robots[0].start': ..."."""
import math
import os

import yaml

from tandem_tools.errors import InputError


class Field:
    def __init__(self, value, file, path=""):
        self.value, self.file, self.path = value, file, path

    @classmethod
    def load(cls, file):
        try:
            with open(file, encoding="utf-8") as f:
                return cls(yaml.safe_load(f), file)
        except OSError as e:
            raise InputError(f"{file}: cannot read: {e.strerror}") from None
        except yaml.YAMLError as e:
            raise InputError(f"{file}: invalid YAML: {e}") from None

    def fail(self, message):
        raise InputError(f"{self.file}: field '{self.path or '<root>'}': {message}")

    def has(self, key):
        return isinstance(self.value, dict) and key in self.value

    def __getitem__(self, key):
        if not isinstance(self.value, dict):
            self.fail(f"expected a map with key '{key}'")
        if key not in self.value:
            self.fail(f"missing required key '{key}'")
        return Field(self.value[key], self.file, f"{self.path}.{key}" if self.path else key)

    def items(self):
        """The elements of a sequence, as fields."""
        if not isinstance(self.value, list):
            self.fail("expected a sequence")
        return [Field(v, self.file, f"{self.path}[{i}]") for i, v in enumerate(self.value)]

    def string(self):
        if not isinstance(self.value, str) or not self.value:
            self.fail(f"expected a non-empty string, got {self.value!r}")
        return self.value

    def number(self):
        if isinstance(self.value, bool) or not isinstance(self.value, (int, float)) or \
                not math.isfinite(self.value):
            self.fail(f"expected a finite number, got {self.value!r}")
        return float(self.value)

    def numbers(self, n):
        values = [f.number() for f in self.items()]
        if len(values) != n:
            self.fail(f"expected {n} numbers, got {len(values)}")
        return values

    def path_relative_to_file(self):
        """A path given relative to the file that names it."""
        return os.path.join(os.path.dirname(self.file), self.string())
