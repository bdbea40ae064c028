"""Estimators, fit results, diagnostics and cross-validation."""
from shipid.identify.estimators import ESTIMATORS, OLS, ConstrainedLS, Ridge, make_estimator
from shipid.identify.fit import fit_model
from shipid.identify.nonlinear import NonlinearLS
from shipid.identify.result import Coefficient, FitResult

__all__ = ["OLS", "Ridge", "ConstrainedLS", "NonlinearLS", "ESTIMATORS", "make_estimator", "fit_model",
           "FitResult", "Coefficient"]
