"""Learning for [ParallelScara]'s defect sorting: data, the CNN classifier, the autoencoder, outlier rules, ONNX deploy.

``import labkit.learn`` does not import torch: the networks import it when they are built or
trained (extra ``ml``). The deployment side (:class:`OnnxClassifier`, :class:`OnnxAutoencoder`)
runs exported models with OpenCV's dnn and never imports torch. :func:`save_model` /
:func:`load_model` keep a trained network in an ``.npz`` file; :func:`pretrained_autoencoder`
is the trained autoencoder shipped with labkit (:mod:`labkit.learn.pretrained`).

The package imports its submodules when a name is first used (``labkit.learn.DefectCNN``
imports :mod:`labkit.learn.cnn`), so importing one of them -- on the Pi, only
:mod:`labkit.learn.deploy` -- does not load the others.
"""

from labkit._lazy import lazy_exports

# where each public name lives; the submodule is imported on first use (labkit._lazy)
_WHERE = {
    "labkit.learn.autoencoder": ["ConvAutoencoder", "build_autoencoder"],
    "labkit.learn.cnn": ["DefectCNN", "build_cnn"],
    "labkit.learn.camera": ["CAMERA_RANGES", "SHIFTS", "ToneCalibration", "apply_camera", "draw_camera",
                            "tone_quantiles"],
    "labkit.learn.data": ["CLASSES", "DEFECT_KINDS", "HELD_OUT_DEFECTS", "PAPER_COUNTS", "PartsDataset", "ZeroCentre", "autoencoder_split",
                          "make_parts_dataset", "render_sample", "rotate_augment", "split_dataset", "to_gray"],
    "labkit.learn.evaluation": ["GlobalStatsClassifier", "STAT_NAMES", "bootstrap_interval", "false_alarm_rate",
                                "false_alarm_threshold", "global_statistics", "rate_by"],
    "labkit.learn.suite": ["LOW_SEVERITY", "SUITE_SEED", "evaluate_shifts", "format_shifts", "shifted_suite"],
    "labkit.learn.deploy": ["OnnxAutoencoder", "OnnxClassifier", "OnnxSpec", "export_onnx", "inference_footprint",
                            "load_onnx"],
    "labkit.learn.folder": ["capture_crops", "load_image_folder", "save_crops"],
    "labkit.learn.metrics": ["classification_report", "confusion_matrix", "plot_confusion_matrix",
                             "precision_recall_f1"],
    "labkit.learn.outliers": ["AutoencoderDetector", "LatentDistanceDetector", "MIN_ABOVE", "ReconstructionDetector",
                              "threshold_rejection"],
    "labkit.learn.baselines": ["BaselineDetector", "PCAReconstruction", "SHIPPED_DIGITS_AUTOENCODER",
                               "baseline_detectors", "compare_detectors", "detector_benchmark", "detector_metrics",
                               "digits_task", "flat_gray"],
    "labkit.learn.tsne_rule": ["TSNERadiusRule", "radius_rule"],
    "labkit.learn.plots": ["pixel_axes", "plot_embedding", "plot_latent_images", "plot_reconstructions",
                           "plot_training"],
    "labkit.learn.pretrained": ["data_fingerprint", "load_model", "pretrained_autoencoder", "save_model"],
    "labkit.learn.demo_classifier": ["DEMO_DATA", "DEMO_PARTS", "SHIPPED_MODEL", "train_demo_classifier"],
    "labkit.learn.lab_cnn": ["LAB_CNN_DATA", "LAB_CNN_PARAMS", "SHIPPED_CNN", "lab_cnn_data", "pretrained_cnn", "train_lab_cnn"],
}

__all__, __getattr__, __dir__ = lazy_exports(__name__, _WHERE)
