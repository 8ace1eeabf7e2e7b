"""Reading values out of Prometheus text, for tests that compare before and after."""
from __future__ import annotations

from prometheus_client.parser import text_string_to_metric_families


def metric(text: str, name: str, **labels) -> float:
    """The sample `name` whose labels include `labels`; 0 when there is none yet."""
    total = 0.0
    for family in text_string_to_metric_families(text):
        for s in family.samples:
            if s.name == name and all(s.labels.get(k) == v for k, v in labels.items()):
                total += s.value
    return total
