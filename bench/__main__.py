"""``python -m bench``: run every section, print its table, write BENCHMARKS.md.

A section is a title and a function returning :class:`harness.report.Row` s; its docstring is
the method printed above its table. Add one by appending a line to ``SECTIONS``.
"""

from app.api.threads import one_blas_thread
from bench import (
    core,
    diagnosis,
    diagnosis_rates,
    identification,
    input_design,
    input_design_flight,
    measurements,
    simulation,
)
from harness.report import OUTPUT, Section, document, markdown_table
from load import run as load

SECTIONS: list[Section] = [
    ("Compute core, in process: 2 inputs x 5 outputs", core.in_process),
    ("HTTP service, POST /v1/frequency-response, both inputs", core.http),
    ("Fit: 11 parameters, 4 channels x 100 frequencies", identification.fit_rows),
    ("Diagnosis: the whole catalog", diagnosis.timing_rows),
    ("Diagnosis: identification and false-positive rates", diagnosis.rate_rows),
    ("Diagnosis rates (issue 11): false positives on null cases", diagnosis_rates.null_rows),
    ("Diagnosis rates (issue 11): single hidden effects found", diagnosis_rates.hit_rows),
    ("Diagnosis rates (issue 11): hidden sensor lags", diagnosis_rates.sensor_rows),
    (
        "Diagnosis (issue 11): full catalog, 2 inputs x 5 outputs, two records",
        diagnosis_rates.timing_rows,
    ),
    ("Measurements: estimation from 1,000,000 samples x 5 channels", measurements.estimation),
    (
        "Measurements: conditioned estimation, 2 inputs x 5 outputs, beside scipy csd",
        measurements.two_input_estimation,
    ),
    ("Measurements: period detection in 1,000,000 samples", measurements.period_detection),
    ("Measurements: POST /v1/compare, 4 channels x 200 frequencies", measurements.compare_latency),
    ("Simulation: 100,000 samples, 2 inputs", simulation.simulation_rows),
    ("Input design (issue 22): predicted and realised bounds, T-37", input_design.design_rows),
    (
        "Input design (issue 22): flown in JSBSim, t6texan2, open loop and with a leveller",
        input_design_flight.design_rows,
    ),
    (load.TITLE, load.rows),
]


def main() -> None:
    """Run the sections in order (BLAS on one thread, as in the service's processes), then say
    which figures miss their goals."""
    one_blas_thread()
    results = []
    for title, measure in SECTIONS:
        print(f"## {title}", flush=True)
        rows = measure()
        print(markdown_table(rows), end="\n\n", flush=True)
        results.append((title, " ".join((measure.__doc__ or "").split()), rows))
    OUTPUT.write_text(document(results))
    misses = [row.measurement for _, _, rows in results for row in rows if row.passed is False]
    print(f"wrote {OUTPUT}; " + (f"goals missed: {misses}" if misses else "every goal met"))


if __name__ == "__main__":
    main()
