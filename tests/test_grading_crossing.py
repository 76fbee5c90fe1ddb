"""What crosses from the student's kernel to the checker (labkit.grading.crossing), and the checker's plan.

Round trips of every type that crosses, and hostile texts a forged student kernel could send: each
must come back as plain data or as AnswerError, never as an object of the sender's choosing.
"""

import base64
import json

import numpy as np
import pytest
from nbformat.v4 import new_code_cell

from labkit.errors import JointLimitError, UnreachableError
from labkit.grading.checker_code import hidden_asserts
from labkit.grading.crossing import AnswerError, decode, encode, encode_error
from labkit.grading.scopes import cell_names, plan


@pytest.mark.parametrize("value", [
    None, True, 0, -3, 2 ** 80, 1.5, float("inf"), complex(1, -2), "text", [1, [2, (3, None)]],
    {"a": 1, 2: "b", (1, 2): [3.0]}, np.arange(6, dtype=np.int16).reshape(2, 3), np.float32(2.5),
    np.array(["ab", "c"]), np.zeros((0, 3)), np.array(True), np.eye(3)[:, ::2]])
def test_plain_data_round_trips(value):
    back = decode(encode(value))
    if isinstance(value, (np.ndarray, np.generic)):
        assert type(back) is type(value) and back.dtype == value.dtype and np.shape(back) == np.shape(value)
        assert np.array_equal(back, value)
    else:
        assert back == value and type(back) is type(value)


def test_nan_round_trips():
    assert np.isnan(decode(encode(float("nan"))))


def test_subclasses_cross_as_their_base_type():
    class Yes(float):
        def __eq__(self, other):
            return True
    class Arr(np.ndarray):
        pass
    assert type(decode(encode(Yes(2.0)))) is float and decode(encode(Yes(2.0))) != 3.0
    a = decode(encode(np.zeros(3).view(Arr)))
    assert type(a) is np.ndarray


def test_objects_of_the_notebook_are_refused_with_their_type():
    class Robot:
        pass
    with pytest.raises(AnswerError, match="object of type .*Robot, which the grader does not pass"):
        decode(encode({"r": [Robot()]}))
    with pytest.raises(AnswerError, match="dtype object"):
        decode(encode(np.array([1, "a", None], dtype=object)))
    with pytest.raises(AnswerError, match="generator"):
        decode(encode(x for x in range(3)))


def test_exceptions_cross_as_labkit_or_builtin_classes_only():
    with pytest.raises(UnreachableError, match="too far"):
        decode(encode_error(UnreachableError("too far")))
    with pytest.raises(JointLimitError) as info:
        decode(encode_error(JointLimitError("j", joint=2, value=1.5, qlim=(0.0, 1.0))))
    assert (info.value.joint, info.value.value, info.value.qlim) == (2, 1.5, (0.0, 1.0))
    class Mine(ValueError):  # the notebook's own class: the nearest base a test can name
        pass
    with pytest.raises(ValueError, match="x") as info:
        decode(encode_error(Mine("x")))
    assert type(info.value) is ValueError
    class Exit(BaseException):
        pass
    with pytest.raises(AnswerError, match="class the notebook defines"):
        decode(encode_error(Exit("x")))


@pytest.mark.parametrize("text, why", [
    ('{"value": {"dtype": "|O", "shape": [1], "data": ""}}', "does not cross"),
    ('{"value": {"dtype": "<f8", "shape": [1000000000], "data": ""}}', "do not match"),
    ('{"value": {"dtype": "<f8", "shape": [-1], "data": ""}}', "malformed shape"),
    ('{"value": {"dtype": "[(\'a\', \'O\')]", "shape": [1], "data": ""}}', "does not cross|malformed"),
    ("[" * 100000 + "]" * 100000, "malformed"),
    ('{"value": {"tuple": {"dtype": "<f8"}}}', "malformed"),
    ('{"value": {"dict": [[[1], 2]]}}', "list"),
    ('{"value": 1, "extra": 2}', "malformed"),
    ('{"error": {"chain": [["builtins", "SystemExit"], ["builtins", "KeyboardInterrupt"]], "message": "x"}}',
     "class the notebook defines"),
    ('{"error": {"chain": [["os", "system"]], "message": "x"}}', "class the notebook defines"),
    ('{"value": {"dataclass": ["os", "system"], "fields": {}}}', "not one of labkit's"),
    ('{"value": {"dataclass": ["labkit.grading.sandbox", "Sandbox"], "fields": {}}}', "not one of labkit's"),
    ('{"value": {"torch": {"layer": "Module", "args": {}}}}', "does not rebuild"),
    ('{"value": {"int": "' + "9" * 20000 + '"}}', "malformed"),
    ("not json", "malformed"),
])
def test_forged_texts_are_refused(text, why):
    with pytest.raises(AnswerError, match=why):
        decode(text)


def test_a_huge_text_is_refused_before_parsing(monkeypatch):
    import labkit.grading.crossing as crossing
    monkeypatch.setattr(crossing, "MAX_BYTES", 100)
    with pytest.raises(AnswerError, match="larger than"):
        decode(json.dumps({"value": "x" * 200}))


def test_bytes_of_an_array_are_exactly_its_buffer():
    raw = np.array([1.0, -2.0]).tobytes()
    text = json.dumps({"value": {"dtype": "<f8", "shape": [2], "data": base64.b64encode(raw).decode()}})
    assert decode(text).tolist() == [1.0, -2.0]
    with pytest.raises(AnswerError):
        decode(text.replace('"shape": [2]', '"shape": [3]'))


def test_torch_networks_are_rebuilt_by_torch():
    torch = pytest.importorskip("torch")
    net = torch.nn.Sequential(torch.nn.Conv2d(3, 4, 3, padding=1), torch.nn.ReLU(), torch.nn.MaxPool2d(2),
                              torch.nn.Flatten(), torch.nn.Linear(4 * 4 * 4, 2))
    back = decode(encode(net))
    x = torch.randn(2, 3, 8, 8)
    assert torch.allclose(back(x), net(x))
    assert [type(m) for m in back] == [type(m) for m in net]

    class Sneaky(torch.nn.Linear):
        def forward(self, x):
            return torch.zeros(1)
    with pytest.raises(AnswerError, match="Sneaky"):
        decode(encode(torch.nn.Sequential(Sneaky(2, 2))))
    huge = {"torch": {"layer": "Linear", "args": {"in_features": 100000, "out_features": 100000, "bias": True},
                      "state": {}}}
    with pytest.raises(AnswerError, match="parameters"):
        decode(json.dumps({"value": huge}))


def test_cell_names_follow_module_scope():
    binds, reads, imports = cell_names("%matplotlib inline\nimport numpy.linalg\nfrom math import pi as PI\n"
                                       "for i, (a, b) in enumerate(x):\n    c = a\nwith open(f) as fh:\n    pass\n"
                                       "def g():\n    global G\n    G = 1\n    local = 2\nlambda z: z\n"
                                       "[w for w in y]\nif (n := 3):\n    del c")
    assert binds == {"numpy", "PI", "i", "a", "b", "c", "fh", "g", "G", "n"}
    assert {"x", "f", "y", "z", "w", "a"} <= reads and "print" not in reads
    assert imports == {"numpy": "numpy"}


def test_the_plan_takes_answers_from_the_student_and_lab_names_from_the_checker():
    cells = [new_code_cell("import numpy as np\nref = 2"), new_code_cell("fig = draw(ref)"),
             new_code_cell("def f(x):\n    return x\nk = 3"), new_code_cell("ref = ref * 2"),
             new_code_cell("assert f(ref) == k\nassert np.isclose(np.pi, 3.14159, atol=1e-5)"),
             new_code_cell("later = k")]
    kinds = {2: "answer", 4: "test"}
    p = plan(cells, lambda c: kinds.get(cells.index(c), "lab"))
    assert p.checker_cells == [0, 3, 4]          # the draw cell and the last lab cell stay in the student's kernel
    assert p.fetch[4] == ["f", "k"] and p.fetch[3] == [] and p.fetch[0] == []


def test_hidden_asserts_keep_the_message_when_the_condition_raises():
    src = ("x = [1, 2]\n### BEGIN HIDDEN TESTS\nfor n in (1, 2):\n    assert len(x) == 3 + n[0], f'x has {len(x)} items'\n"
           "### END HIDDEN TESTS")
    code = hidden_asserts(src, "BEGIN HIDDEN TESTS", "END HIDDEN TESTS")
    ns = {}
    from labkit.grading import checker_code
    exec(checker_code.CHECKER_SIDE.split("def _labkit_checker")[0], ns)  # nothing before the function
    failures = []

    def hidden_failure(exc, message):
        failures.append((type(exc).__name__, message() if message else None))
        raise AssertionError("stop")
    ns["_labkit_hidden_failure"] = hidden_failure
    with pytest.raises(AssertionError, match="stop"):
        exec(code, ns)
    assert failures[0] == ("TypeError", "x has 2 items")
    assert "BEGIN HIDDEN" not in code and "x = [1, 2]" in code


def test_validate_warns_about_a_lab_cell_that_reads_what_only_a_test_binds():
    """lab07's 3-D demo once drew the test's cameras (K, R): with the tests in the checker it failed silently."""
    import os
    from labkit.grading import core
    from labkit.grading import notebook as nbk
    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "solutions",
                        "lab07_localisation.ipynb")
    nb = nbk.read_notebook(path)
    assert not [w for w in nbk.notebook_warnings(nb, path) if "only test cell" in str(w)]
    demo = next(c for c in nb.cells if core.grade_id(c) == "lab07-demo-3d")
    demo.source = "\n".join(line for line in demo.source.split("\n") if not line.startswith(("K = ", "R = ")))
    found = [str(w) for w in nbk.notebook_warnings(nb, path) if "only test cell" in str(w)]
    assert len(found) == 2 and "reads 'K'" in found[0] and "reads 'R'" in found[1] and "test_two_cameras" in found[0]
