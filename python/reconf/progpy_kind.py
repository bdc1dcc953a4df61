"""placeholder"""
def progpy_kind(*a, **k):
    raise NotImplementedError
