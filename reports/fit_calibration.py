"""The fit's calibration across bands (:mod:`tests.identification.test_fit_calibration`), band by
band: RMS z and the share beyond 2 sigma against their 99 % intervals, the whitened errors, and
each derivative's mean z: ``python -m reports.fit_calibration`` (about 2 minutes)."""

from tests.identification.test_fit_calibration import (
    BANDS,
    beyond_interval,
    chi_square_interval,
    errors,
    fitted,
    summary,
)


def main() -> None:
    names = list(fitted("default", 0).estimates)
    for band in BANDS:
        s = summary(band)
        z, _, _ = errors(band)
        first = fitted(band, 0)
        print(
            f"{band}: RMS z {s['rms_z']:.3f} {chi_square_interval(s['count'], s['scale'])}, "
            f"beyond 2 {100 * s['beyond_z']:.1f} % "
            f"{beyond_interval(s['count'], s['scale'])}; whitened RMS {s['rms_w']:.3f} "
            f"{chi_square_interval(s['count'])}, beyond {100 * s['beyond_w']:.1f} % "
            f"{beyond_interval(s['count'])}; a = {s['scale']:.2f}; residual rho "
            f"{first.residual.correlation:.2f}"
        )
        print(
            "  mean z: " + " ".join(f"{n} {m:+.2f}" for n, m in zip(names, z.mean(0), strict=True))
        )


if __name__ == "__main__":
    main()
