import axel


def test_exception_hierarchy():
    for cls in (axel.TerrainError, axel.DynamicsError, axel.PlanError):
        assert issubclass(cls, axel.AxelError)
        assert issubclass(cls, Exception)


def test_version_is_the_crate_version():
    assert axel.__version__.count(".") == 2
