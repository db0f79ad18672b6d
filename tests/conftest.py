"""Project-wide pytest options."""


def pytest_addoption(parser):
    parser.addoption("--regen-golden", action="store_true", default=False,
                     help="rewrite the golden regression images instead of comparing to them")
